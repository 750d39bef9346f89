#pragma once
// Quality measures of a vertex correspondence phi: S -> T (Sec. 4.2.2, Eqs. 9 and 10).
#include <Eigen/Core>
#include <functional>

#include "unfold/common/source_distances.hpp"

namespace unfold::metrics {

// ground_truth_distortion takes the TARGET's distances as SourceDistances (common/): from target
// vertex `source` to every target vertex (an m-vector, units of the target; +infinity for
// unreachable vertices). `source` is the origin of the distance field, a target vertex. Example:
// with `const unfold::geodesic::EdgeGraphGeodesics g(V_t, F_t);` (built once),
// [&g](int s) { return g.distances(s); }. It may call it concurrently from several threads
// (options.parallel).

/// How many sources Eq. 9 averages and how the diameter is found.
struct DistortionOptions {
  /// Evaluate at most this many source vertices (0 = all). When more have a ground truth, a
  /// deterministic evenly strided subset of them is used: the k-th of the K known ones for
  /// k = floor(j K / max_sources), j = 0 .. max_sources - 1.
  int max_sources = 1000;
  /// Farthest-point sweeps estimating the target's geodesic diameter (below 2 counts as 2).
  int diameter_sweeps = 4;
  /// The target's geodesic diameter if known (> 0); 0 = estimate it.
  double diameter = 0.0;
  /// Call the distance callback in parallel (oneTBB); it must then be thread-safe.
  bool parallel = true;
};

/// Eq. 9's D and what it was measured on.
struct Distortion {
  double value = 0.0;          ///< D of Eq. 9, in [0, 1]
  double diameter = 0.0;       ///< the normalizing geodesic diameter of the target (units)
  int evaluated_sources = 0;   ///< source vertices averaged over
  int geodesic_queries = 0;    ///< callback calls (diameter sweeps included)
  int unreachable = 0;         ///< evaluated pairs whose geodesic distance was infinite (counted as 1)
};

/// Eq. 9: D = mean over evaluated source vertices i of g(ground_truth[i], map[i]) / diameter,
/// g being the target geodesic distance given by `target_distances`.
/// - map, ground_truth: n-vectors of target vertex indices per source vertex (0-based);
///   ground_truth[i] < 0 marks "unknown" and excludes vertex i.
/// - Normalization: the maximum geodesic distance on the target is 1. Unless options.diameter is
///   given, it is estimated by farthest-point sweeps with the callback, starting from the lowest
///   ground-truth vertex among the evaluated sources (each sweep jumps to the farthest finite vertex), and raised to
///   the largest finite distance met in the evaluation queries, so every term is <= 1. Infinite
///   distances (map and ground truth in different components) count as 1.
/// - Cost: one callback call per distinct ground-truth target among the evaluated sources (sources
///   are grouped by it) plus at most max(2, diameter_sweeps) calls; hence at most max_sources + max(2, sweeps).
/// Throws unfold::Error on size mismatches, out-of-range indices or a callback result too short
/// for an index it is read at.
Distortion ground_truth_distortion(const Eigen::VectorXi& map, const Eigen::VectorXi& ground_truth,
                                   const SourceDistances& target_distances, const DistortionOptions& options = {});

/// Eq. 10, the correspondence cost D': mean over source vertices i of ||v_i - w_map[i]|| with the
/// largest term normalized to 1, i.e. mean(d) / max(d), in [0, 1] (0 when every distance is 0).
/// V_source_aligned (n x 3) is the source already aligned to V_target (m x 3); map is an n-vector
/// of target vertex indices. Dimensionless. Distances up to 1e-9 times the target's bounding-box
/// diagonal count as 0, so an exact match scores 0 rather than a ratio of round-off.
double correspondence_cost(const Eigen::MatrixXd& V_source_aligned, const Eigen::MatrixXd& V_target,
                           const Eigen::VectorXi& map);

}  // namespace unfold::metrics
