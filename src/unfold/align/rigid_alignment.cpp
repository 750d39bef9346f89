#include "unfold/align/rigid_alignment.hpp"

#include <Eigen/Geometry>

#include "unfold/common/error.hpp"

namespace unfold::align {

void best_rigid_transform(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::Matrix3d& R,
                          Eigen::RowVector3d& t) {
  if (A.rows() != B.rows() || A.cols() != 3 || B.cols() != 3 || A.rows() == 0)
    throw Error("rigid alignment needs two non-empty n x 3 point sets of equal size");
  // Umeyama's least-squares fit without scaling (Kabsch): reflections, which are not rigid
  // motions, are excluded by flipping the weakest axis.
  const Eigen::Matrix4d T = Eigen::umeyama(A.transpose(), B.transpose(), false);
  R = T.topLeftCorner<3, 3>();
  t = T.topRightCorner<3, 1>().transpose();
}

double aligned_rms_distance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  Eigen::Matrix3d R;
  Eigen::RowVector3d t;
  best_rigid_transform(A, B, R, t);
  const Eigen::MatrixXd moved = (A * R.transpose()).rowwise() + t;
  return std::sqrt((moved - B).rowwise().squaredNorm().mean());
}

}  // namespace unfold::align
