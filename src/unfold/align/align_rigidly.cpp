#include "unfold/align/align_rigidly.hpp"

#include <tbb/parallel_for.h>

#include "unfold/common/error.hpp"

namespace unfold::align {
namespace {

// Rows floor(j n / k), j < k, of V (all of V when k is 0 or at least n).
Eigen::MatrixXd strided_rows(const Eigen::MatrixXd& V, int k) {
  const Eigen::Index n = V.rows();
  if (k <= 0 || k >= n) return V;
  Eigen::MatrixXd S(k, V.cols());
  for (Eigen::Index j = 0; j < k; ++j) S.row(j) = V.row(j * n / k);
  return S;
}

RigidAlignmentResult align_from_frames(const Eigen::MatrixXd& V_source, const Eigen::MatrixXd& V_target,
                                       const PrincipalFrame& fs, const PrincipalFrame& ft,
                                       const RigidAlignmentOptions& options) {
  if (options.hypothesis_icp_iterations < 0 || options.icp.max_iterations < 0 || options.hypothesis_sample_points < 0)
    throw Error("rigid alignment: iteration and sample counts must be non-negative");
  const ClosestPoints source_tree(V_source), target_tree(V_target);
  const Eigen::MatrixXd source_sample = strided_rows(V_source, options.hypothesis_sample_points);
  const Eigen::MatrixXd target_sample = strided_rows(V_target, options.hypothesis_sample_points);
  const std::vector<RigidTransform> hypotheses = pca_hypotheses(fs, ft, options.pca);
  const int h_count = static_cast<int>(hypotheses.size());
  std::vector<RigidTransform> refined(h_count);
  std::vector<double> scores(h_count);
  IcpOptions few = options.icp;
  few.max_iterations = options.hypothesis_icp_iterations;
  tbb::parallel_for(0, h_count, [&](int h) {
    const IcpResult refinement = icp(source_sample, target_tree, hypotheses[h], few);
    const RigidTransform& T = refinement.transform;
    refined[h] = T;
    // As symmetric_mean_distance, on the samples. ICP's mean distance is the forward half: the
    // same queries of the same points, made once more here before.
    scores[h] = 0.5 * (refinement.mean_distance +
                       T.scale * mean_closest_distance(target_sample, source_tree, T.inverse()));
  });
  int best = 0;
  for (int h = 1; h < h_count; ++h)
    if (scores[h] < scores[best]) best = h;

  const IcpResult final_icp = icp(V_source, target_tree, refined[best], options.icp);
  RigidAlignmentResult r;
  r.transform = final_icp.transform;
  r.mean_distance = final_icp.mean_distance;
  // symmetric_mean_distance's forward half is the ICP's own mean distance (V_source to the target).
  r.symmetric_mean_distance =
      0.5 * (final_icp.mean_distance + final_icp.transform.scale * mean_closest_distance(
                                                                        V_target, source_tree, final_icp.transform.inverse()));
  r.hypothesis = best;
  r.iterations = final_icp.iterations;
  r.converged = final_icp.converged;
  r.hypothesis_scores = std::move(scores);
  return r;
}

}  // namespace

RigidAlignmentResult align_rigidly(const Eigen::MatrixXd& V_source, const Eigen::MatrixXd& V_target,
                                   const RigidAlignmentOptions& options) {
  return align_from_frames(V_source, V_target, principal_frame(V_source), principal_frame(V_target), options);
}

RigidAlignmentResult align_rigidly(const Eigen::MatrixXd& V_source, const Eigen::MatrixXi& F_source,
                                   const Eigen::MatrixXd& V_target, const Eigen::MatrixXi& F_target,
                                   const RigidAlignmentOptions& options) {
  return align_from_frames(V_source, V_target, principal_frame(V_source, F_source),
                           principal_frame(V_target, F_target), options);
}

}  // namespace unfold::align
