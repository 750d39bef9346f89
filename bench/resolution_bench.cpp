// Resolution and sampling robustness (Sec. 4.3, Fig. 13; issue 12): every shape is unfolded at
// its input resolution and after simplification to about 1.3K irregular tets, and the two
// canonical poses are compared after rigid alignment (symmetric mean surface-to-surface distance
// / sqrt(area), metrics::aligned_surface_distance); the same for least-squares MDS.
//   resolution_bench MESH... [--coarse-vertices 450] [--solver newton]
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/mds/mds_canonical_form.hpp"
#include "unfold/mesh/simplify_surface.hpp"
#include "unfold/metrics/aligned_surface_distance.hpp"
#include "unfold/solve/canonical_pose.hpp"
#include "unfold/solve/process_settings.hpp"

int main(int argc, char** argv) {
  unfold::solve::configure_process_for_solving();  // as the unfold CLI, so its solve times compare
  CLI::App app{"canonical poses at full and at low resolution, ours beside least-squares MDS"};
  std::vector<std::string> inputs;
  int coarse_vertices = 450;
  std::string solver = "newton", charge = "linear";
  // The README's table was measured with the pose defaults before session 12: linear charge, -pY.
  double quality = 0;
  app.add_option("meshes", inputs, "surface meshes")->required();
  app.add_option("--charge", charge, "charge form (linear or log)")->capture_default_str()->check(CLI::IsMember({"linear", "log"}));
  app.add_option("--quality", quality, "TetGen radius-edge bound (0 = none)")->capture_default_str();
  app.add_option("--coarse-vertices", coarse_vertices, "vertices of the simplified mesh (about 1.3K tets at 450)")
      ->capture_default_str();
  app.add_option("--solver", solver, "newton or ipopt")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  using Clock = std::chrono::steady_clock;
  std::printf("| %-12s | %6s | %6s | %6s | %6s | %9s | %9s | %9s | %7s |\n", "shape", "verts", "tets", "coarse", "c-tets",
              "input", "ours", "LS-MDS", "ours s");
  std::printf("|%s|\n", "--------------|--------|--------|--------|--------|-----------|-----------|-----------|---------");
  double sum_input = 0, sum_ours = 0, sum_mds = 0;
  int shapes = 0;
  for (const std::string& path : inputs) {
    try {
      const unfold::io::SurfaceMesh fine = unfold::io::read_surface(path);
      unfold::io::SurfaceMesh coarse;
      unfold::mesh::simplify_surface(fine.V, fine.F, coarse_vertices, coarse.V, coarse.F);
      unfold::solve::CanonicalPoseOptions options;
      options.solver = solver;
      options.charge = *unfold::energy::charge_form_from_name(charge);
      options.tet.quality = quality;
      const auto t0 = Clock::now();
      const auto pose_fine = unfold::solve::canonical_pose(fine.V, fine.F, options);
      const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      const auto pose_coarse = unfold::solve::canonical_pose(coarse.V, coarse.F, options);
      const Eigen::MatrixXd mds_fine = unfold::mds::mds_canonical_form(fine.V, fine.F, unfold::mds::MdsMethod::LeastSquares);
      const Eigen::MatrixXd mds_coarse =
          unfold::mds::mds_canonical_form(coarse.V, coarse.F, unfold::mds::MdsMethod::LeastSquares);
      unfold::metrics::AlignedSurfaceDistanceOptions rigid, mirror;
      mirror.allow_reflections = true;
      const double d_input = unfold::metrics::aligned_surface_distance(fine.V, fine.F, coarse.V, coarse.F, rigid);
      const double d_ours = unfold::metrics::aligned_surface_distance(pose_fine.V, fine.F, pose_coarse.V, coarse.F, rigid);
      const double d_mds = unfold::metrics::aligned_surface_distance(mds_fine, fine.F, mds_coarse, coarse.F, mirror);
      std::string name = std::filesystem::path(path).filename().string();
      name = name.substr(0, name.find('.'));
      std::printf("| %-12s | %6lld | %6lld | %6lld | %6lld | %9.4f | %9.4f | %9.4f | %7.1f |%s\n", name.c_str(),
                  static_cast<long long>(fine.V.rows()), static_cast<long long>(pose_fine.T.rows()),
                  static_cast<long long>(coarse.V.rows()), static_cast<long long>(pose_coarse.T.rows()), d_input, d_ours,
                  d_mds, seconds,
                  pose_fine.solve.converged && pose_coarse.solve.converged ? "" : " (a solve did not converge)");
      std::fflush(stdout);
      sum_input += d_input;
      sum_ours += d_ours;
      sum_mds += d_mds;
      ++shapes;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "resolution_bench: error: %s: %s\n", path.c_str(), e.what());
      return 1;
    }
  }
  std::printf("mean over %d shapes: input %.4f  ours %.4f  LS-MDS %.4f  (distance / sqrt(area), lower = closer)\n", shapes,
              sum_input / shapes, sum_ours / shapes, sum_mds / shapes);
  return 0;
}
