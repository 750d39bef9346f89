#include "unfold/align/rigid_alignment.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include "unfold/common/error.hpp"

namespace unfold::align {

void best_rigid_transform(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::Matrix3d& R,
                          Eigen::RowVector3d& t) {
  if (A.rows() != B.rows() || A.cols() != 3 || B.cols() != 3 || A.rows() == 0)
    throw Error("rigid alignment needs two non-empty n x 3 point sets of equal size");
  const Eigen::RowVector3d ca = A.colwise().mean(), cb = B.colwise().mean();
  const Eigen::Matrix3d H = (A.rowwise() - ca).transpose() * (B.rowwise() - cb);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  // Reflections are not rigid motions: flip the weakest axis when needed.
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1.0;
  R = svd.matrixV() * D * svd.matrixU().transpose();
  t = cb - ca * R.transpose();
}

double aligned_rms_distance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  Eigen::Matrix3d R;
  Eigen::RowVector3d t;
  best_rigid_transform(A, B, R, t);
  const Eigen::MatrixXd moved = (A * R.transpose()).rowwise() + t;
  return std::sqrt((moved - B).rowwise().squaredNorm().mean());
}

}  // namespace unfold::align
