#pragma once
// A pose guide: a pull of chosen vertices toward a target shape up to a rigid motion,
//   E_g = (w / 2) sum_i m_i ||xc_i - R t_i||^2 / sum_i m_i,
// xc the state with its centroid at 0, t the targets (centred), R the best rotation of t onto xc
// (Kabsch, recomputed at every x, so E_g ignores rigid motions like the rest of Eq. 4; by the
// envelope theorem its gradient is that with R held fixed). Used to start the unfolding from a
// pose-invariant shape (an MDS canonical form): the local minimum the solver then reaches depends
// far less on the input pose. Not part of the paper's energy; it is released before the end.
#include <Eigen/Core>

namespace unfold::energy {

class PoseGuide {
 public:
  PoseGuide() = default;  ///< inactive
  /// targets: n x 3 (normalized units, any translation), weights m: n (>= 0, some > 0),
  /// strength w > 0. Throws unfold::Error for mismatched sizes or no positive weight.
  PoseGuide(const Eigen::MatrixXd& targets, const Eigen::VectorXd& weights, double strength);

  bool active() const { return strength_ > 0; }
  /// E_g at the dofs x (3n, vertex-major); 0 when inactive.
  double energy(const Eigen::VectorXd& x) const;
  /// Adds scale * grad E_g into g (3n).
  void add_gradient(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& g) const;
  /// The curvature of E_g per coordinate of vertex i with R held fixed, w m_i / sum m (the
  /// centring's rank-3 coupling left out, so a Newton solver sees a positive diagonal).
  double hessian_diagonal(int i) const { return active() ? strength_ * weights_[i] / weight_sum_ : 0.0; }

 private:
  // Centred state and the rotated targets R t (both 3 x n).
  void align(const Eigen::VectorXd& x, Eigen::Matrix3Xd& xc, Eigen::Matrix3Xd& rt) const;
  Eigen::Matrix3Xd targets_;  // centred with the weights
  Eigen::VectorXd weights_;
  double weight_sum_ = 0, strength_ = 0;
};

}  // namespace unfold::energy
