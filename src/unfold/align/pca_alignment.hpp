#pragma once
// PCA pose normalization between two shapes [Kazhdan 2007]: centres, principal axes, and the
// axis-matching hypotheses that remove the sign / order ambiguity of the axes.
#include <Eigen/Core>
#include <vector>

#include "unfold/align/closest_points.hpp"
#include "unfold/align/rigid_transform.hpp"

namespace unfold::align {

/// Centre and principal axes of a shape.
struct PrincipalFrame {
  Eigen::RowVector3d centre = Eigen::RowVector3d::Zero();  ///< centroid (units)
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();      ///< columns: unit axes, decreasing variance, det +1
  Eigen::Vector3d variances = Eigen::Vector3d::Zero();     ///< variance along each axis, decreasing (units^2)
};

/// Vertex-weighted frame of the points V (n x 3, n >= 1): every vertex has weight 1/n.
/// Depends on the sampling density (a densely sampled hand pulls the axes towards it).
PrincipalFrame principal_frame(const Eigen::MatrixXd& V);

/// Area-weighted frame of the surface (V n x 3, F m x 3 triangles): the exact centroid and second
/// moments of the uniform area measure on the triangles, hence independent of the sampling.
/// Falls back to the vertex-weighted frame when the total area is zero.
PrincipalFrame principal_frame(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Which PCA hypotheses to generate.
struct PcaOptions {
  /// Also return the 24 mirror-image hypotheses (R with det -1). Off: only proper rotations.
  bool allow_reflections = false;
  /// Scale the source so that its RMS radius (sqrt of the summed variances) equals the target's.
  bool normalize_scale = false;
};

/// The transforms mapping the source frame onto the target frame with every signed permutation
/// of the axes: R = A_t P A_s^T, t = c_t - s c_s R^T. With det P = +1 these are the 24 proper
/// rotations (hypothesis 0 is P = identity, i.e. axes matched in order); with reflections allowed
/// the 24 with det P = -1 follow. Trying them all removes the sign and order ambiguity of the
/// axes, including axes whose variances are (nearly) equal.
std::vector<RigidTransform> pca_hypotheses(const PrincipalFrame& source, const PrincipalFrame& target,
                                           const PcaOptions& options = {});

/// Symmetric mean closest-point distance between the source moved by T and the target (units):
/// (mean_i d(T s_i, target) + mean_j d(t_j, T source)) / 2. The second half queries the source
/// tree with T^-1 t_j (rigid motions preserve distances; with scale s it is multiplied by s), so
/// neither tree is rebuilt per transform.
double symmetric_mean_distance(const ClosestPoints& source_tree, const ClosestPoints& target_tree,
                               const RigidTransform& T);

/// Mean closest-point distance from the source points V_source (n x 3) moved by T to the target
/// (in the target's units; V_source must be in the same).
double mean_closest_distance(const Eigen::MatrixXd& V_source, const ClosestPoints& target_tree,
                             const RigidTransform& T);

/// Result of pca_align.
struct PcaAlignment {
  RigidTransform transform;               ///< best hypothesis, source -> target
  int hypothesis = 0;                     ///< its index in pca_hypotheses()
  double symmetric_mean_distance = 0.0;   ///< its score (units of the target)
  std::vector<double> scores;             ///< score of every hypothesis, in order
};

/// PCA alignment alone (no ICP): every hypothesis scored by symmetric_mean_distance, lowest wins
/// (first one on ties). Vertex-weighted frames; see the overload for area weighting.
PcaAlignment pca_align(const Eigen::MatrixXd& V_source, const Eigen::MatrixXd& V_target, const PcaOptions& options = {});

/// Same with area-weighted frames of the surfaces (V_source, F_source) and (V_target, F_target).
PcaAlignment pca_align(const Eigen::MatrixXd& V_source, const Eigen::MatrixXi& F_source,
                       const Eigen::MatrixXd& V_target, const Eigen::MatrixXi& F_target,
                       const PcaOptions& options = {});

}  // namespace unfold::align
