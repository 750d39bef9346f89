#pragma once
// A pose guide: a pull of chosen vertices toward a target shape up to a rigid motion,
//   E_g = (w / 2) (1 / m) sum_{i in S} ||x_i - (R t_i + c)||^2,
// S the m guided vertices, t their targets, (R, c) the best rigid motion of the targets onto the
// current x_S (Kabsch, align::best_rigid_transform, recomputed at every x, so E_g ignores rigid
// motions like the rest of Eq. 4; by the envelope theorem its gradient is the one with (R, c)
// held fixed). Used to start the unfolding from a pose-invariant shape (an MDS canonical form):
// the local minimum the solver then reaches depends less on the input pose. Not part of the
// paper's energy; canonical_pose releases it before the final solve unless told to keep it
// (CanonicalPoseOptions::guide_keep).
#include <Eigen/Core>
#include <vector>

namespace unfold::energy {

/// A pull of some vertices toward target positions up to a rigid motion (the guided start of
/// CanonicalPoseOptions::guide), added to Eq. 4 with its derivatives.
class PoseGuide {
 public:
  PoseGuide() = default;  ///< inactive
  /// n: number of vertices of the state; vertices: the m >= 3 guided ones (distinct, < n);
  /// targets: m x 3 (normalized units, any rigid placement); strength w > 0. Throws
  /// unfold::Error otherwise.
  PoseGuide(int n, const std::vector<int>& vertices, const Eigen::MatrixXd& targets, double strength);

  bool active() const { return strength_ > 0; }  ///< adds to the energy
  /// E_g at the dofs x (3n, vertex-major); 0 when inactive.
  double energy(const Eigen::VectorXd& x) const;
  /// Adds scale * grad E_g into g (3n).
  void add_gradient(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& g) const;
  /// The curvature of E_g per coordinate of vertex i with (R, c) held fixed: w / m for a guided
  /// vertex, else 0 (so a Newton solver sees a positive diagonal).
  double hessian_diagonal(int i) const { return guided_.empty() || !guided_[i] ? 0.0 : strength_ / targets_.rows(); }

 private:
  // x_S - (R t + c), m x 3.
  Eigen::MatrixXd residual(const Eigen::VectorXd& x) const;
  std::vector<int> vertices_;
  std::vector<char> guided_;
  Eigen::MatrixXd targets_;
  double strength_ = 0;
};

}  // namespace unfold::energy
