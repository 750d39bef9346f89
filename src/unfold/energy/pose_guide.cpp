#include "unfold/energy/pose_guide.hpp"

#include <Eigen/Dense>

#include "unfold/common/error.hpp"

namespace unfold::energy {

PoseGuide::PoseGuide(const Eigen::MatrixXd& targets, const Eigen::VectorXd& weights, double strength) {
  if (targets.cols() != 3 || targets.rows() != weights.size()) throw Error("pose guide: targets and weights differ in size");
  if (!(strength > 0) || !targets.allFinite() || (weights.array() < 0).any() || !(weights.sum() > 0))
    throw Error("pose guide: needs a positive strength, finite targets and some positive weight");
  weights_ = weights;
  weight_sum_ = weights.sum();
  strength_ = strength;
  targets_ = targets.transpose();
  const Eigen::Vector3d mean = targets_ * weights_ / weight_sum_;
  targets_.colwise() -= mean;
}

void PoseGuide::align(const Eigen::VectorXd& x, Eigen::Matrix3Xd& xc, Eigen::Matrix3Xd& rt) const {
  xc = Eigen::Map<const Eigen::Matrix3Xd>(x.data(), 3, x.size() / 3);
  xc.colwise() -= xc.rowwise().mean();
  // Kabsch on the weighted targets (the state's weighted mean offset is a translation, which the
  // centring already ignores up to the weights; R needs only the covariance).
  const Eigen::Vector3d mean = xc * weights_ / weight_sum_;
  const Eigen::Matrix3d cov = (xc.colwise() - mean) * weights_.asDiagonal() * targets_.transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  rt = svd.matrixU() * D * svd.matrixV().transpose() * targets_;
  rt.colwise() += mean;  // the best translation too: E_g then ignores every rigid motion
}

double PoseGuide::energy(const Eigen::VectorXd& x) const {
  if (!active()) return 0.0;
  Eigen::Matrix3Xd xc, rt;
  align(x, xc, rt);
  return 0.5 * strength_ * ((xc - rt).colwise().squaredNorm() * weights_).value() / weight_sum_;
}

void PoseGuide::add_gradient(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& g) const {
  if (!active()) return;
  Eigen::Matrix3Xd xc, rt;
  align(x, xc, rt);
  Eigen::Matrix3Xd d = (xc - rt) * weights_.asDiagonal() * (scale * strength_ / weight_sum_);
  d.colwise() -= d.rowwise().mean();  // through the centring
  Eigen::Map<Eigen::Matrix3Xd>(g.data(), 3, g.size() / 3) += d;
}

}  // namespace unfold::energy
