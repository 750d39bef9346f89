#pragma once
// Correspondence-cost matching of canonical poses (Sec. 4.2.3, Eq. 10, after Jain and Zhang 2007):
// align two canonical poses rigidly (PCA hypotheses, then ICP), match closest points and average
// the distances between matched points.
//
// Departures from the paper, both so that costs compare across a database:
// - each shape is reduced to points sampled uniformly by area on its surface (independent of the
//   mesh resolution and cheap to align), centred and scaled to unit RMS radius, so a cost is a
//   fraction of the shape's size ("the maximum term normalized to 1" in the paper: it leaves the
//   scale open; a mean over a unit-size shape keeps the cost meaningful for every pair);
// - the cost is symmetric: (mean query -> model + mean model -> query) / 2, so a model that
//   covers the query but has extra parts (a table and a chair) is not a perfect match.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "unfold/align/align_rigidly.hpp"

namespace unfold::retrieval {

/// Samples (at least 4) and alignment of the correspondence cost.
struct CorrespondenceCostOptions {
  int samples = 500;       ///< surface points per shape
  std::uint64_t seed = 1;  ///< of the area sampling (fixed: the same shape always gives the same points)
  /// The alignment of the sample sets. Reflections are allowed: canonical poses of one class may be
  /// mirror images (left and right hands).
  align::RigidAlignmentOptions alignment = default_alignment();

  static align::RigidAlignmentOptions default_alignment() {
    align::RigidAlignmentOptions a;
    a.pca.allow_reflections = true;
    a.hypothesis_icp_iterations = 3;
    a.hypothesis_sample_points = 200;
    a.icp.max_iterations = 30;
    a.icp.relative_tolerance = 1e-4;
    return a;
  }
};

/// options.samples points (rows, k x 3) drawn uniformly by area on the triangles F (m x 3) of V
/// (n x 3), with a generator seeded by options.seed, then centred at their mean and scaled to unit
/// RMS distance from it (dimensionless). Throws unfold::Error for an empty or zero-area surface or
/// non-finite coordinates.
Eigen::MatrixXd correspondence_samples(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                       const CorrespondenceCostOptions& options = {});

/// The correspondence cost between two sample sets from correspondence_samples (k x 3 each):
/// the symmetric mean closest-point distance after the best rigid alignment (dimensionless,
/// 0 for identical sets). With the default options and 500 samples: at most 48 hypotheses x 5
/// batches x 200 points (48K) plus (31 + 1) x 500 for the final ICP and score, so up to about 64K
/// kd-tree queries (fewer when ICP converges early).
double correspondence_cost(const Eigen::MatrixXd& samples_query, const Eigen::MatrixXd& samples_model,
                           const CorrespondenceCostOptions& options = {});

/// The N x N cost matrix of N sample sets: entry (i, j) = correspondence_cost(i, j), computed once
/// per unordered pair (the cost is symmetric up to the alignment's local optimum; the lower of
/// the two directions is not searched) and in parallel over pairs; diagonal 0. `progress`, when
/// set, is called with the number of pairs done so far (from any thread, serialized).
Eigen::MatrixXf correspondence_cost_matrix(const std::vector<Eigen::MatrixXd>& samples,
                                           const CorrespondenceCostOptions& options = {},
                                           const std::function<void(std::int64_t done, std::int64_t total)>& progress = {});

}  // namespace unfold::retrieval
