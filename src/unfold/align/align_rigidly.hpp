#pragma once
// One-call rigid registration of two shapes: PCA hypotheses [Kazhdan 2007], each refined by a few
// ICP steps, then full ICP [Besl and McKay 1992] from the best (Sec. 4.2.2 of the paper).
#include <Eigen/Core>
#include <vector>

#include "unfold/align/icp.hpp"
#include "unfold/align/pca_alignment.hpp"
#include "unfold/align/rigid_transform.hpp"

namespace unfold::align {

/// How align_rigidly() searches: PCA hypotheses, their short ICP refinement, the final ICP.
struct RigidAlignmentOptions {
  PcaOptions pca;                      ///< reflections / scale normalization (both off by default)
  int hypothesis_icp_iterations = 5;   ///< ICP steps refining every PCA hypothesis before ranking
  /// Points of each shape used while refining and ranking the hypotheses (0 = all): an evenly
  /// strided subset (rows floor(j n / k)) when a shape has more. The final ICP uses every vertex.
  int hypothesis_sample_points = 2000;
  IcpOptions icp;                      ///< the final ICP from the best refined hypothesis
};

/// The best rigid alignment found and how every hypothesis scored.
struct RigidAlignmentResult {
  RigidTransform transform;              ///< source -> target: V_aligned = transform.apply(V_source)
  double mean_distance = 0.0;            ///< mean source -> target closest-point distance after ICP (units)
  double symmetric_mean_distance = 0.0;  ///< (source -> target + target -> source) / 2 after ICP (units)
  int hypothesis = 0;                    ///< chosen PCA hypothesis (index into pca_hypotheses())
  int iterations = 0;                    ///< iterations of the final ICP
  bool converged = false;                ///< the final ICP met its tolerance
  std::vector<double> hypothesis_scores; ///< symmetric mean distance of every refined hypothesis
                                         ///< (on the hypothesis samples)
};

/// Rigidly aligns the source points V_source (n x 3) to V_target (m x 3): each PCA hypothesis of
/// pca_hypotheses() (vertex-weighted frames) gets `hypothesis_icp_iterations` ICP steps on the
/// source sample, the one with the lowest symmetric mean closest-point distance (source sample to
/// target plus target sample to source, over 2) wins (first on ties), and full ICP on all source
/// vertices runs from it. Hypotheses are processed in parallel (oneTBB); the result does not
/// depend on the thread count. Cost, with k = hypothesis_icp_iterations: at most k + 2 batches of
/// kd-tree queries per hypothesis (k + 1 in its ICP, 1 more to score it: the forward half of the
/// score is ICP's own mean distance) of min(hypothesis_sample_points, n or m) points, for 24
/// hypotheses (48 with pca.allow_reflections); then (final ICP iterations + 1) batches of n and one
/// of m for the final score.
RigidAlignmentResult align_rigidly(const Eigen::MatrixXd& V_source, const Eigen::MatrixXd& V_target,
                                   const RigidAlignmentOptions& options = {});

/// Same with area-weighted PCA frames of the surfaces (F_* are m x 3 triangles); ICP and all
/// distances still use the vertices. Preferable for non-uniformly sampled meshes.
RigidAlignmentResult align_rigidly(const Eigen::MatrixXd& V_source, const Eigen::MatrixXi& F_source,
                                   const Eigen::MatrixXd& V_target, const Eigen::MatrixXi& F_target,
                                   const RigidAlignmentOptions& options = {});

}  // namespace unfold::align
