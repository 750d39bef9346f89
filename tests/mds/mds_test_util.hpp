#pragma once
// Helpers shared by the MDS tests.
#include <Eigen/Core>
#include <Eigen/SVD>
#include <random>

namespace unfold::mds_test {

/// k random points in [0,1]^dims (fixed seed).
inline Eigen::MatrixXd random_points(int k, int dims, unsigned seed) {
  std::mt19937 rng(seed);
  Eigen::MatrixXd P(k, dims);
  for (int i = 0; i < k; ++i)
    for (int c = 0; c < dims; ++c) P(i, c) = static_cast<double>(rng()) / rng.max();
  return P;
}

/// Euclidean distances between the rows of A (a x d) and B (b x d): a x b.
inline Eigen::MatrixXd euclidean_distances(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  Eigen::MatrixXd D(A.rows(), B.rows());
  for (Eigen::Index j = 0; j < B.rows(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i) D(i, j) = (A.row(i) - B.row(j)).norm();
  return D;
}

/// RMS residual of the best orthogonal transform (reflections allowed) plus translation taking
/// rows of A onto rows of B (same shape).
inline double procrustes_rms(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const Eigen::MatrixXd Ac = A.rowwise() - A.colwise().mean();
  const Eigen::MatrixXd Bc = B.rowwise() - B.colwise().mean();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Ac.transpose() * Bc, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::MatrixXd Q = svd.matrixU() * svd.matrixV().transpose();
  return std::sqrt((Ac * Q - Bc).squaredNorm() / static_cast<double>(A.rows()));
}

}  // namespace unfold::mds_test
