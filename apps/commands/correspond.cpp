// unfold correspond A B -o MAP: vertex correspondence between two shapes in canonical pose by
// rigid alignment (PCA hypotheses + ICP) and closest points (Sec. 4.2.2), with Eq. 9 / Eq. 10.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cli_common.hpp"
#include "unfold/align/align_rigidly.hpp"
#include "unfold/align/correspondence.hpp"
#include "unfold/common/error.hpp"
#include "unfold/geodesic/edge_graph_distance.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/io/text_scanner.hpp"
#include "unfold/metrics/correspondence_measures.hpp"
#include "unfold/common/json_text.hpp"

namespace unfold::cli {

/// What correspond_surfaces computes for a source surface S and a target surface T.
struct SurfaceCorrespondence {
  align::RigidAlignmentResult alignment;  ///< S -> T rigid transform and ICP statistics
  Eigen::MatrixXd V_source_aligned;       ///< S's vertices moved onto T (n x 3)
  Eigen::VectorXi map;                    ///< per vertex of S, its closest vertex of T (0-based)
};

/// The correspondence step of Sec. 4.2.2 on two surfaces given as they are (n x 3 / m x 3 vertices,
/// triangles): area-weighted PCA hypotheses refined by ICP, then closest target vertices. Applied
/// to the canonical poses of two raw shapes it is the paper's method; the caller decides what the
/// surfaces are (the command passes its inputs unchanged).
SurfaceCorrespondence correspond_surfaces(const Eigen::MatrixXd& V_source, const Eigen::MatrixXi& F_source,
                                          const Eigen::MatrixXd& V_target, const Eigen::MatrixXi& F_target,
                                          const align::RigidAlignmentOptions& options) {
  SurfaceCorrespondence c;
  c.alignment = align::align_rigidly(V_source, F_source, V_target, F_target, options);
  c.V_source_aligned = c.alignment.transform.apply(V_source);
  c.map = align::correspond_closest_points(c.V_source_aligned, V_target);
  return c;
}

namespace {

/// --ground-truth: "identity" (vertex i -> i) or a file with one target index per line, -1 = unknown.
Eigen::VectorXi read_ground_truth(const std::string& spec, Eigen::Index source_vertices, Eigen::Index target_vertices,
                                  const std::string& target_path) {
  if (spec == "identity") {
    if (source_vertices != target_vertices)
      throw Error(target_path, fmt::format("--ground-truth identity needs as many vertices as the source ({} vs {})",
                                           target_vertices, source_vertices));
    return Eigen::VectorXi::LinSpaced(source_vertices, 0, static_cast<int>(source_vertices) - 1);
  }
  const std::string text = io::read_file_bytes(spec);
  Eigen::VectorXi gt(source_vertices);
  Eigen::Index count = 0;
  size_t pos = 0;
  int line = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string s = text.substr(pos, end - pos);
    pos = end + 1;
    ++line;
    if (const size_t hash = s.find('#'); hash != std::string::npos) s.erase(hash);
    const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
    if (a == std::string::npos) continue;
    s = s.substr(a, b - a + 1);
    long long v = 0;
    size_t used = 0;
    try {
      v = std::stoll(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    // Quoted as the mesh readers do: control bytes replaced, long lines cut.
    if (used != s.size())
      throw Error(spec, fmt::format("line {}: expected one vertex index, found {}", line, io::detail::quote(s)));
    // The count first: an extra line is the file's defect, whatever index it holds.
    if (count == source_vertices)
      throw Error(spec, fmt::format("line {}: more entries than the {} source vertices", line, source_vertices));
    if (v < -1 || v >= target_vertices)
      throw Error(spec, fmt::format("line {}: vertex index {} out of range (target has {} vertices; -1 = unknown)",
                                    line, v, target_vertices));
    gt[count++] = static_cast<int>(v);
  }
  if (count != source_vertices)
    throw Error(spec, fmt::format("{} entries for {} source vertices (one line per source vertex)", count,
                                  source_vertices));
  // With no known match there is nothing to measure: a distortion of 0 would read as perfect.
  if ((gt.array() < 0).all()) throw Error(spec, "every entry is -1 (unknown): no known match to measure against");
  return gt;
}

std::string map_text(const Eigen::VectorXi& map) {
  std::string out;
  out.reserve(static_cast<size_t>(map.size()) * 7);
  for (Eigen::Index i = 0; i < map.size(); ++i) fmt::format_to(std::back_inserter(out), "{}\n", map[i]);
  return out;
}

}  // namespace

void add_correspond_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "correspond", "match the vertices of two surfaces in canonical pose (rigid alignment + closest points)");
  struct Args {
    std::string source, target, output, ground_truth, report, aligned_out;
    align::RigidAlignmentOptions align;
    metrics::DistortionOptions distortion;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("A", args->source, "source surface, e.g. a canonical pose (.off .obj .ply .stl, optionally .gz/.xz)")
      ->required();
  cmd->add_option("B", args->target, "target surface, same kinds")->required();
  cmd->add_option("-o,--output", args->output, "the map: one line per vertex of A, in order, its vertex of B (0-based)")
      ->required();
  cmd->add_option("--ground-truth", args->ground_truth,
                  "'identity' (vertex i of A is vertex i of B, as in SCAPE) or a file like MAP (-1 = unknown): "
                  "prints the distortion D of Eq. 9, geodesics along the edges of B as given");
  cmd->add_option("--report", args->report, "write a JSON report");
  cmd->add_option("--aligned-out", args->aligned_out, "write A rigidly aligned onto B (a surface)");
  cmd->add_flag("--allow-reflections", args->align.pca.allow_reflections,
                "also try mirror images of A (the transform may then be a reflection)");
  cmd->add_flag("--normalize-scale", args->align.pca.normalize_scale,
                "scale A so that its RMS radius equals B's before aligning");
  cmd->add_option("--hypothesis-iterations", args->align.hypothesis_icp_iterations,
                  "ICP steps refining each PCA hypothesis (24 rotations; 48 with --allow-reflections)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--hypothesis-points", args->align.hypothesis_sample_points,
                  "vertices of each shape used to refine and rank the hypotheses (evenly strided; 0 = all)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--max-iterations", args->align.icp.max_iterations, "ICP iteration limit for the best hypothesis")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--tolerance", args->align.icp.relative_tolerance, "ICP stops at this relative change of the mean distance")
      ->capture_default_str()
      ->check(positive());
  auto* max_sources = cmd->add_option("--max-sources", args->distortion.max_sources,
                                      "with --ground-truth: vertices of A evaluated for D (evenly strided subset; 0 = all)")
                          ->capture_default_str()
                          ->check(non_negative());
  max_sources->needs(cmd->get_option("--ground-truth"));
  cmd->callback([args] {
    const auto start = std::chrono::steady_clock::now();
    const auto limit = apply_thread_limit();
    // Every output checked before the work and before the first is written.
    check_output(args->output);
    if (!args->aligned_out.empty()) check_surface_output(args->aligned_out);
    check_output(args->report);
    check_distinct_outputs({args->output, args->aligned_out, args->report},
                           {args->source, args->target, args->ground_truth == "identity" ? "" : args->ground_truth});
    const io::SurfaceMesh A = io::read_surface(args->source);
    const io::SurfaceMesh B = io::read_surface(args->target);
    if (A.V.rows() == 0) throw Error(args->source, "the surface has no vertices");
    if (B.V.rows() == 0) throw Error(args->target, "the surface has no vertices");
    // A surface at one point has no frame to align (PCA would fail without naming the file).
    for (const auto& [path, mesh] : {std::pair{&args->source, &A}, std::pair{&args->target, &B}})
      if (!((mesh->V.colwise().maxCoeff() - mesh->V.colwise().minCoeff()).maxCoeff() > 0))
        throw Error(*path, "all vertices lie at one point: the surface has no extent to align");
    check_surface_extent(args->source, A.V, A.F);  // ICP failed on a 1e200 surface naming no file
    check_surface_extent(args->target, B.V, B.F);
    Eigen::VectorXi ground_truth;
    if (!args->ground_truth.empty())
      ground_truth = read_ground_truth(args->ground_truth, A.V.rows(), B.V.rows(), args->target);
    const double seconds_read = seconds_since(start);

    const auto align_start = std::chrono::steady_clock::now();
    const SurfaceCorrespondence c = correspond_surfaces(A.V, A.F, B.V, B.F, args->align);
    const double seconds_align = seconds_since(align_start);
    info(fmt::format("aligned: hypothesis {}, {} ICP iterations{}, mean distance {:.6g} in {:.2f} s",
                     c.alignment.hypothesis, c.alignment.iterations, c.alignment.converged ? "" : " (not converged)",
                     c.alignment.mean_distance, seconds_align));
    if (!c.alignment.converged)
      warn(fmt::format("ICP stopped after {} iterations without meeting its tolerance", c.alignment.iterations));
    const double cost = metrics::correspondence_cost(c.V_source_aligned, B.V, c.map);

    metrics::Distortion distortion;
    double seconds_distortion = 0.0;
    if (ground_truth.size() > 0) {
      const auto d_start = std::chrono::steady_clock::now();
      const geodesic::EdgeGraphGeodesics graph(B.V, B.F);  // built once for the up to 1004 distance fields
      distortion = metrics::ground_truth_distortion(
          c.map, ground_truth, [&graph](int s) { return graph.distances(s); }, args->distortion);
      seconds_distortion = seconds_since(d_start);
      info(fmt::format("distortion over {} vertices with {} geodesic queries in {:.2f} s", distortion.evaluated_sources,
                       distortion.geodesic_queries, seconds_distortion));
      if (distortion.unreachable > 0)
        warn(fmt::format("{} matches lie in another component of B than their ground truth (counted as 1)",
                         distortion.unreachable));
    }

    std::printf("icp_mean_distance %.9g\n", c.alignment.mean_distance);
    std::printf("correspondence_cost %.9g\n", cost);
    if (ground_truth.size() > 0) std::printf("distortion %.9g\n", distortion.value);
    // The files come after the data on stdout, and only when it was written (a full disk there
    // left the map behind with exit code 1); then all of them in one step.
    flush_standard_output();
    std::vector<std::pair<std::filesystem::path, std::string>> files = {{args->output, map_text(c.map)}};
    if (!args->aligned_out.empty())
      for (auto& file : io::surface_files(args->aligned_out, c.V_source_aligned, A.F)) files.push_back(std::move(file));

    if (!args->report.empty()) {
      const auto& T = c.alignment.transform;
      nlohmann::json j;
      j["source"] = {{"path", args->source}, {"vertices", A.V.rows()}, {"faces", A.F.rows()}};
      j["target"] = {{"path", args->target}, {"vertices", B.V.rows()}, {"faces", B.F.rows()}};
      j["map"] = args->output;
      j["transform"] = {{"R", {{T.R(0, 0), T.R(0, 1), T.R(0, 2)}, {T.R(1, 0), T.R(1, 1), T.R(1, 2)},
                               {T.R(2, 0), T.R(2, 1), T.R(2, 2)}}},
                        {"t", {T.t[0], T.t[1], T.t[2]}},
                        {"scale", T.scale},
                        {"convention", "aligned = scale * R * a + t"}};
      j["alignment"] = {{"pca_weighting", "area"},
                        {"hypothesis", c.alignment.hypothesis},
                        {"hypotheses", c.alignment.hypothesis_scores.size()},
                        {"hypothesis_scores", c.alignment.hypothesis_scores},
                        {"hypothesis_icp_iterations", args->align.hypothesis_icp_iterations},
                        {"hypothesis_sample_points", args->align.hypothesis_sample_points},
                        {"allow_reflections", args->align.pca.allow_reflections},
                        {"normalize_scale", args->align.pca.normalize_scale},
                        {"icp_iterations", c.alignment.iterations},
                        {"icp_converged", c.alignment.converged},
                        {"icp_mean_distance", c.alignment.mean_distance},
                        {"symmetric_mean_distance", c.alignment.symmetric_mean_distance}};
      j["correspondence_cost"] = cost;
      if (ground_truth.size() > 0)
        j["distortion"] = {{"value", distortion.value},
                           {"ground_truth", args->ground_truth},
                           {"geodesics", "edge-graph shortest paths on B as given"},
                           {"diameter", distortion.diameter},
                           {"evaluated_sources", distortion.evaluated_sources},
                           {"max_sources", args->distortion.max_sources},
                           {"geodesic_queries", distortion.geodesic_queries},
                           {"unreachable", distortion.unreachable}};
      j["seconds"] = {{"read", seconds_read},
                      {"align_and_match", seconds_align},
                      {"distortion", seconds_distortion},
                      {"total", seconds_since(start)}};
      j["peak_rss_mb"] = peak_rss_mb();
      files.emplace_back(args->report, json_text(j, 2) + "\n");
    }
    io::write_files_atomic(files);
  });
}

}  // namespace unfold::cli
