// unfold evaluate ORIGINAL CANONICAL: the measures of Sec. 4.2.2 for a canonical pose: stretch S
// (Eq. 7, along edges and with heat-method geodesics), geodesic error A (Eq. 8) and extents.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <unordered_set>

#include "cli_common.hpp"
#include "unfold/common/error.hpp"
#include "unfold/geodesic/edge_graph_distance.hpp"
#include "unfold/geodesic/farthest_point_sampling.hpp"
#include "unfold/geodesic/heat_geodesics.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/metrics/geodesic_metrics.hpp"
#include "unfold/common/json_text.hpp"

namespace unfold::cli {
namespace {

nlohmann::json extent_json(const metrics::Extent& e) {
  return {{"min", {e.min[0], e.min[1], e.min[2]}},
          {"max", {e.max[0], e.max[1], e.max[2]}},
          {"size", {e.size()[0], e.size()[1], e.size()[2]}},
          {"diagonal", e.diagonal()}};
}

// The share of the canonical surface's edges that are also edges of the original (undirected).
// A canonical pose written with the original's vertex order shares all of them, or most when a
// polygon was split the other way; a file whose vertices were renumbered (an STL round trip merges
// and renumbers them) shares almost none, and every measure below would compare unrelated vertices.
double shared_edge_fraction(const Eigen::MatrixXi& F_original, const Eigen::MatrixXi& F_canonical) {
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b)); };
  std::unordered_set<std::uint64_t> original;
  original.reserve(3 * F_original.rows());
  for (Eigen::Index f = 0; f < F_original.rows(); ++f)
    for (int k = 0; k < 3; ++k) original.insert(key(F_original(f, k), F_original(f, (k + 1) % 3)));
  std::size_t shared = 0, total = 0;
  for (Eigen::Index f = 0; f < F_canonical.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      ++total;
      shared += original.count(key(F_canonical(f, k), F_canonical(f, (k + 1) % 3)));
    }
  return total == 0 ? 0.0 : static_cast<double>(shared) / static_cast<double>(total);
}

}  // namespace

void add_evaluate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "evaluate", "stretch S (Eq. 7) and geodesic error A (Eq. 8) of a canonical pose against its original");
  struct Args {
    std::string original, canonical, report;
    int samples = 1000;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("original", args->original, "original surface (.off .obj .ply .stl, optionally .gz/.xz)")
      ->required();
  cmd->add_option("canonical", args->canonical, "its canonical pose: same vertices in the same order")->required();
  cmd->add_option("--samples", args->samples,
                  "farthest-point samples of the original for Eq. 8 (all vertices if the surface has fewer; at most "
                  "10000: Eq. 8 compares k x k distance matrices, about 4 GB at 10000)")
      ->capture_default_str()
      // 2 samples give one distance per surface, which Eq. 8's normalization makes 1 on both: A = 0 always.
      ->check(count_within(3, 10000));
  cmd->add_option("--report", args->report, "write the results as a JSON report");
  cmd->add_flag("--json", args->json, "print the JSON report on stdout instead of the table");
  cmd->callback([args] {
    const auto start = std::chrono::steady_clock::now();
    const auto limit = apply_thread_limit();
    check_output(args->report);
    check_distinct_outputs({args->report}, {args->original, args->canonical});
    const io::SurfaceMesh original = io::read_surface(args->original);
    const io::SurfaceMesh canonical = io::read_surface(args->canonical);
    if (original.V.rows() != canonical.V.rows())
      throw Error(args->canonical, fmt::format("has {} vertices but the original {} has {}: a canonical pose keeps "
                                               "the original's vertices in the original's order",
                                               canonical.V.rows(), args->original, original.V.rows()));
    if (original.F.rows() == 0) throw Error(args->original, "has no triangles");
    // Geodesics on a 1e-100 surface failed with "no usable triangle", on valid triangles.
    check_surface_extent(args->original, original.V, original.F);
    check_surface_extent(args->canonical, canonical.V, canonical.F.rows() > 0 ? canonical.F : original.F);
    if (canonical.F != original.F) {
      const double shared = shared_edge_fraction(original.F, canonical.F);
      if (shared < 0.9)
        throw Error(args->canonical,
                    fmt::format("only {:.0f} % of its edges are edges of the original {}: its vertices are not in the "
                                "original's order (an .stl file merges and renumbers them; write the pose as .off, .obj "
                                "or .ply)",
                                100 * shared, args->original));
      warn(fmt::format("{}: its faces differ from the original's ({:.1f} % of its edges shared); evaluating with the "
                       "original's faces",
                       args->canonical, 100 * shared));
    }
    const Eigen::MatrixXi& F = original.F;

    // Eq. 7 along edges.
    auto t0 = std::chrono::steady_clock::now();
    // Each stage's error names the surface it measured (the stages do not know the files).
    const std::string& orig = args->original;
    const std::string& canon = args->canonical;
    const double g0_edge = with_file_context(orig, [&] { return geodesic::edge_graph_diameter(original.V, F); });
    const double g1_edge = with_file_context(canon, [&] { return geodesic::edge_graph_diameter(canonical.V, F); });
    const double seconds_edge = seconds_since(t0);
    // Eq. 7 with heat geodesics; the original's solver is reused for Eq. 8.
    t0 = std::chrono::steady_clock::now();
    const geodesic::HeatGeodesics heat_original =
        with_file_context(orig, [&] { return geodesic::HeatGeodesics(original.V, F); });
    const geodesic::DiameterEstimate g0 =
        with_file_context(orig, [&] { return geodesic::heat_geodesic_diameter(heat_original); });
    const geodesic::DiameterEstimate g1 = with_file_context(
        canon, [&] { return geodesic::heat_geodesic_diameter(geodesic::HeatGeodesics(canonical.V, F)); });
    const double seconds_heat = seconds_since(t0);
    const auto& comps = heat_original.components();
    if (comps.count > 1 || comps.largest < 0 || comps.vertex_count[comps.largest] < original.V.rows())
      info(fmt::format("{}: {} components; measuring the largest ({} of {} vertices)", args->original, comps.count,
                       comps.largest < 0 ? 0 : comps.vertex_count[comps.largest], original.V.rows()));
    // Eq. 8.
    t0 = std::chrono::steady_clock::now();
    const metrics::GeodesicErrorResult A =
        with_file_context(orig, [&] { return metrics::geodesic_error(heat_original, canonical.V, args->samples); });
    const double seconds_A = seconds_since(t0);

    const metrics::Extent x0 = metrics::extent(original.V, F), x1 = metrics::extent(canonical.V, F);
    auto stretch = [](double a, double b) { return a > 0 ? 100.0 * (b - a) / a : 0.0; };
    const double s_edge = stretch(g0_edge, g1_edge), s_heat = stretch(g0.length, g1.length);
    // No geodesic is shorter than a straight line, so on one component the geodesic diameter is at
    // least the extent along any axis. Heat-method distances on degenerate or folded triangles (MDS
    // forms) can fall far below it: say so rather than print an impossible stretch silently. The
    // sweeps' diameter is a lower bound and the heat method is off by a few percent on good
    // meshes, so only a shortfall of more than 5 % counts (a straight limb's diameter is its extent).
    auto check_heat = [&](const std::string& file, double diameter, const metrics::Extent& x) {
      const double side = x.size().maxCoeff();
      if (comps.count == 1 && diameter < 0.95 * side)
        warn(fmt::format("{}: heat-method geodesic diameter {:.6g} is below the surface's extent {:.6g} along an axis, "
                         "which no geodesic can be (degenerate or folded triangles): S (heat) is unreliable, S (edge "
                         "graph) is not affected",
                         file, diameter, side));
    };
    check_heat(args->original, g0.length, x0);
    check_heat(args->canonical, g1.length, x1);

    nlohmann::json j;
    j["original"] = args->original;
    j["canonical"] = args->canonical;
    j["surface"] = {{"vertices", original.V.rows()},
                    {"faces", F.rows()},
                    {"components", comps.count},
                    {"largest_component_vertices", comps.largest < 0 ? 0 : comps.vertex_count[comps.largest]}};
    j["stretch_percent"] = {{"edge_graph", s_edge}, {"heat", s_heat}};
    j["geodesic_diameter"] = {{"edge_graph", {{"original", g0_edge}, {"canonical", g1_edge}}},
                              {"heat", {{"original", g0.length}, {"canonical", g1.length}}}};
    j["geodesic_error"] = {{"A", A.value},
                           {"samples", A.samples.size()},
                           {"samples_requested", args->samples},
                           {"sample_radius", A.sample_radius},
                           {"geodesics", "heat"}};
    j["extent"] = {{"original", extent_json(x0)}, {"canonical", extent_json(x1)}};
    j["seconds"] = {{"stretch_edge_graph", seconds_edge},
                    {"stretch_heat", seconds_heat},
                    {"geodesic_error", seconds_A},
                    {"total", seconds_since(start)}};
    // Standard output first, flushed: when it cannot be written, the command fails before the
    // report exists (a report beside a failed run would look like a finished one).
    auto write_report = [&] {
      flush_standard_output();
      if (!args->report.empty()) write_json(args->report, j);
    };
    if (args->json) {
      std::fputs((json_text(j, 2) + "\n").c_str(), stdout);
      write_report();
      return;
    }
    auto size = [](const metrics::Extent& e) {
      return fmt::format("{:.6g} x {:.6g} x {:.6g}  (diagonal {:.6g})", e.size()[0], e.size()[1], e.size()[2],
                         e.diagonal());
    };
    std::string out;
    out += fmt::format("{:<26}{}\n", "vertices", original.V.rows());
    out += fmt::format("{:<26}{}\n", "faces", F.rows());
    out += fmt::format("{:<26}{:.2f} %   (g0 {:.6g}, g1 {:.6g})\n", "stretch S (edge graph)", s_edge, g0_edge, g1_edge);
    out += fmt::format("{:<26}{:.2f} %   (g0 {:.6g}, g1 {:.6g})\n", "stretch S (heat)", s_heat, g0.length, g1.length);
    out += fmt::format("{:<26}{:.4f}   ({} samples)\n", "geodesic error A", A.value, A.samples.size());
    out += fmt::format("{:<26}{}\n", "extent original", size(x0));
    out += fmt::format("{:<26}{}\n", "extent canonical", size(x1));
    std::fputs(out.c_str(), stdout);
    write_report();
    info(fmt::format("edge graph {:.2f} s, heat diameters {:.2f} s, Eq. 8 {:.2f} s, total {:.2f} s", seconds_edge,
                     seconds_heat, seconds_A, seconds_since(start)));
  });
}

}  // namespace unfold::cli
