#include "unfold/energy/pose_guide.hpp"

#include "unfold/align/rigid_alignment.hpp"
#include "unfold/common/error.hpp"

namespace unfold::energy {

PoseGuide::PoseGuide(int n, const std::vector<int>& vertices, const Eigen::MatrixXd& targets, double strength)
    : vertices_(vertices), guided_(n, 0), targets_(targets), strength_(strength) {
  if (targets.cols() != 3 || targets.rows() != static_cast<Eigen::Index>(vertices.size()) || vertices.size() < 3)
    throw Error("pose guide: needs at least 3 guided vertices and one target row each");
  if (!(strength > 0) || !targets.allFinite()) throw Error("pose guide: needs a positive strength and finite targets");
  for (int v : vertices) {
    if (v < 0 || v >= n || guided_[v]) throw Error("pose guide: guided vertices must be distinct and in range");
    guided_[v] = 1;
  }
}

Eigen::MatrixXd PoseGuide::residual(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd current(targets_.rows(), 3);
  for (size_t k = 0; k < vertices_.size(); ++k) current.row(static_cast<Eigen::Index>(k)) = x.segment<3>(3 * vertices_[k]).transpose();
  Eigen::Matrix3d R;
  Eigen::RowVector3d c;
  align::best_rigid_transform(targets_, current, R, c);
  return current - ((targets_ * R.transpose()).rowwise() + c);
}

double PoseGuide::energy(const Eigen::VectorXd& x) const {
  if (!active()) return 0.0;
  return 0.5 * strength_ * residual(x).rowwise().squaredNorm().mean();
}

void PoseGuide::add_gradient(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& g) const {
  if (!active()) return;
  const Eigen::MatrixXd r = residual(x) * (scale * strength_ / static_cast<double>(targets_.rows()));
  for (size_t k = 0; k < vertices_.size(); ++k) g.segment<3>(3 * vertices_[k]) += r.row(static_cast<Eigen::Index>(k)).transpose();
}

}  // namespace unfold::energy
