// Geodesic distances on one mesh: heat-method set-up and per-source cost, one exact solve, and
// the heat error against the exact distances from the same source.
//   geodesic_bench [MESH] [--sources 20] [--no-exact]
// MESH defaults to ../shared/data/scape/mesh000.off.xz next to the repository root; when it is
// absent the benchmark says so and exits 0.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>

#include "unfold/common/error.hpp"
#include "unfold/geodesic/exact_geodesics.hpp"
#include "unfold/geodesic/heat_geodesics.hpp"
#include "unfold/io/mesh_io.hpp"

namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
// Process CPU seconds (all threads): next to wall time, it shows how much a busy machine slowed us.
double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }
}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(__FILE__).parent_path().parent_path();
  CLI::App app{"heat-method vs exact geodesic distances on one mesh"};
  std::string mesh_path = (root / ".." / "shared" / "data" / "scape" / "mesh000.off.xz").lexically_normal().string();
  int sources = 20;
  bool no_exact = false;
  app.add_option("mesh", mesh_path, "surface mesh")->capture_default_str();
  app.add_option("--sources", sources, "heat sources to average over")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_flag("--no-exact", no_exact, "skip the exact solve");
  CLI11_PARSE(app, argc, argv);
  if (!fs::exists(mesh_path)) {
    // Only the default (the shared data beside the repo) may be absent; a path given is an error.
    if (app.count("mesh") > 0) {
      std::fprintf(stderr, "geodesic_bench: error: %s: no such file\n", mesh_path.c_str());
      return 1;
    }
    std::printf("geodesic_bench: %s not found, skipping (pass a mesh path)\n", mesh_path.c_str());
    return 0;
  }
  try {
    const unfold::io::SurfaceMesh mesh = unfold::io::read_surface(mesh_path);
    const int n = static_cast<int>(mesh.V.rows());
    auto t0 = std::chrono::steady_clock::now();
    double c0 = cpu_now();
    const unfold::geodesic::HeatGeodesics heat(mesh.V, mesh.F);
    const double setup = since(t0), setup_cpu = cpu_now() - c0;
    const int first = heat.components().largest_component_vertex();
    if (first < 0) throw unfold::Error(mesh_path, "no usable triangle");
    // Sources spread over the vertex range, inside the largest component.
    std::vector<int> list;
    for (int k = 0; static_cast<int>(list.size()) < sources && k < 4 * sources; ++k) {
      const int s = static_cast<int>((static_cast<long long>(k) * n) / sources) % n;
      if (heat.components().label[s] == heat.components().label[first]) list.push_back(s);
    }
    if (list.empty()) list.push_back(first);
    t0 = std::chrono::steady_clock::now();
    c0 = cpu_now();
    Eigen::VectorXd d0;
    for (size_t i = 0; i < list.size(); ++i) {
      Eigen::VectorXd d = heat.distances(list[i]);
      if (i == 0) d0 = std::move(d);
    }
    const double per_source = since(t0) / static_cast<double>(list.size());
    const double per_source_cpu = (cpu_now() - c0) / static_cast<double>(list.size());
    t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd batch = heat.distances(list);
    const double per_source_batch = since(t0) / static_cast<double>(list.size());

    std::printf("mesh: %s\n", mesh_path.c_str());
    std::printf("%-40s %12d\n", "vertices", n);
    std::printf("%-40s %12d\n", "faces", static_cast<int>(mesh.F.rows()));
    std::printf("%-40s %12d\n", "components", heat.components().count);
    std::printf("%-40s %12s %10s\n", "", "wall", "cpu");
    std::printf("%-40s %12.3f %10.3f\n", "heat set-up (s)", setup, setup_cpu);
    std::printf("%-40s %12.4f %10.4f\n",
                fmt::format("heat per source, one at a time (s, {} src)", list.size()).c_str(), per_source,
                per_source_cpu);
    std::printf("%-40s %12.4f\n", "heat per source, batched (s)", per_source_batch);
    if (!no_exact) {
      t0 = std::chrono::steady_clock::now();
      c0 = cpu_now();
      const Eigen::VectorXd e = unfold::geodesic::exact_geodesic_distances(mesh.V, mesh.F, list[0]);
      const double exact_seconds = since(t0), exact_cpu = cpu_now() - c0;
      double max_exact = 0.0, max_diff = 0.0, sum_diff = 0.0, sum_rel = 0.0;
      int count = 0, finite = 0;
      for (int i = 0; i < n; ++i)
        if (std::isfinite(e[i])) {
          max_exact = std::max(max_exact, e[i]);
          max_diff = std::max(max_diff, std::abs(d0[i] - e[i]));
          sum_diff += std::abs(d0[i] - e[i]);
          ++finite;
        }
      for (int i = 0; i < n; ++i)
        if (std::isfinite(e[i]) && e[i] > 0.1 * max_exact) {
          sum_rel += std::abs(d0[i] - e[i]) / e[i];
          ++count;
        }
      std::printf("%-40s %12.3f %10.3f\n", "exact, one source (s)", exact_seconds, exact_cpu);
      std::printf("%-40s %12.5f\n", "max |heat - exact| / max exact", max_diff / max_exact);
      std::printf("%-40s %12.5f\n", "mean |heat - exact| / max exact", finite ? sum_diff / finite / max_exact : 0.0);
      std::printf("%-40s %12.5f\n", "mean |heat - exact| / exact (d > 10%)", count ? sum_rel / count : 0.0);
      std::printf("%-40s %12.6g\n", "largest exact distance", max_exact);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "geodesic_bench: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
