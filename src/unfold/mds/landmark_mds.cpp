#include "unfold/mds/landmark_mds.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "unfold/common/error.hpp"
#include "unfold/mds/mds_detail.hpp"

namespace unfold::mds {

Eigen::MatrixXd landmark_mds(const Eigen::MatrixXd& D_landmarks_to_all, const std::vector<int>& landmark_ids,
                             int dims) {
  const Eigen::Index m = D_landmarks_to_all.rows(), n = D_landmarks_to_all.cols();
  if (static_cast<Eigen::Index>(landmark_ids.size()) != m)
    throw Error("landmark MDS: " + std::to_string(landmark_ids.size()) + " landmark ids for " + std::to_string(m) +
                " distance rows");
  if (m == 0) throw Error("landmark MDS: no landmarks");
  std::vector<char> seen(static_cast<size_t>(n), 0);
  for (int id : landmark_ids) {
    if (id < 0 || id >= n) throw Error("landmark MDS: landmark id " + std::to_string(id) + " out of range");
    if (seen[id]++) throw Error("landmark MDS: landmark id " + std::to_string(id) + " repeated");
  }
  if (!D_landmarks_to_all.allFinite()) throw Error("landmark MDS: distances have non-finite entries");
  Eigen::MatrixXd DL(m, m);
  for (Eigen::Index k = 0; k < m; ++k) DL.col(k) = D_landmarks_to_all.col(landmark_ids[k]);
  const detail::CenteredEigen e = detail::centered_top_eigenpairs(DL, dims, "landmark MDS");
  // L# = Lambda^{-1/2} V^T (dims x m); rows for non-positive eigenvalues stay zero.
  const double floor = 1e-12 * std::max(0.0, e.values[0]);
  Eigen::MatrixXd Lsharp = Eigen::MatrixXd::Zero(dims, m);
  for (int c = 0; c < dims; ++c)
    if (e.values[c] > floor && e.values[c] > 0) Lsharp.row(c) = e.vectors.col(c).transpose() / std::sqrt(e.values[c]);
  // x_a = -1/2 L# (delta_a - delta_mu), all points at once, a block of columns at a time.
  Eigen::MatrixXd X(n, dims);
  constexpr Eigen::Index kBlock = 1024;
  for (Eigen::Index a0 = 0; a0 < n; a0 += kBlock) {
    const Eigen::Index len = std::min(kBlock, n - a0);
    Eigen::MatrixXd delta = D_landmarks_to_all.middleCols(a0, len).array().square();
    delta.colwise() -= e.mean_squared;
    X.middleRows(a0, len).noalias() = -0.5 * (Lsharp * delta).transpose();
  }
  // The landmarks themselves: exactly their classical MDS coordinates (the formula gives them up to
  // rounding; setting them keeps landmark_mds(D, all ids) identical to classical_mds).
  for (int c = 0; c < dims; ++c) {
    const double scale = Lsharp.row(c).isZero(0.0) ? 0.0 : std::sqrt(e.values[c]);
    for (Eigen::Index k = 0; k < m; ++k) X(landmark_ids[k], c) = scale * e.vectors(k, c);
  }
  return X;
}

Eigen::MatrixXd triangulate_from_landmarks(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& D_landmarks_to_all) {
  const Eigen::Index m = Y.rows(), dims = Y.cols(), n = D_landmarks_to_all.cols();
  if (D_landmarks_to_all.rows() != m)
    throw Error("landmark triangulation: " + std::to_string(D_landmarks_to_all.rows()) + " distance rows for " +
                std::to_string(m) + " landmarks");
  if (m == 0) throw Error("landmark triangulation: no landmarks");
  if (!Y.allFinite() || !D_landmarks_to_all.allFinite())
    throw Error("landmark triangulation: non-finite landmark coordinates or distances");
  const Eigen::RowVectorXd c = Y.colwise().mean();
  const Eigen::MatrixXd Yc = Y.rowwise() - c;
  const Eigen::VectorXd s = Yc.rowwise().squaredNorm();
  // Pseudo-inverse of Yc^T Yc (dims x dims) through its eigendecomposition: directions the landmarks
  // do not span get coordinate 0 (relative to the centroid).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Yc.transpose() * Yc);
  const double top = eig.eigenvalues().size() > 0 ? eig.eigenvalues().maxCoeff() : 0.0;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(dims);
  for (Eigen::Index i = 0; i < dims; ++i)
    if (eig.eigenvalues()[i] > 1e-12 * top && eig.eigenvalues()[i] > 0) inv[i] = 1.0 / eig.eigenvalues()[i];
  // P = -1/2 (Yc^T Yc)^+ Yc^T (dims x m).
  const Eigen::MatrixXd P =
      -0.5 * eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose() * Yc.transpose();
  Eigen::MatrixXd X(n, dims);
  constexpr Eigen::Index kBlock = 1024;
  for (Eigen::Index a0 = 0; a0 < n; a0 += kBlock) {
    const Eigen::Index len = std::min(kBlock, n - a0);
    Eigen::MatrixXd delta = D_landmarks_to_all.middleCols(a0, len).array().square();
    delta.colwise() -= s;
    X.middleRows(a0, len).noalias() = (P * delta).transpose();
  }
  X.rowwise() += c;
  return X;
}

}  // namespace unfold::mds
