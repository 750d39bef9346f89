#include "unfold/mds/classical_mds.hpp"

#include <Eigen/Eigenvalues>
#include <Spectra/MatOp/DenseSymMatProd.h>
#include <Spectra/SymEigsSolver.h>
#include <algorithm>
#include <cmath>

#include "unfold/common/error.hpp"
#include "unfold/mds/mds_detail.hpp"

namespace unfold::mds {
namespace detail {

void normalize_column_signs(Eigen::MatrixXd& M) {
  for (Eigen::Index c = 0; c < M.cols(); ++c) {
    Eigen::Index best = 0;
    for (Eigen::Index r = 1; r < M.rows(); ++r)
      if (std::abs(M(r, c)) > std::abs(M(best, c))) best = r;
    if (M.rows() > 0 && M(best, c) < 0) M.col(c) = -M.col(c);
  }
}

namespace {
// One Krylov sequence can miss a repeated eigenvalue (a symmetric shape's top three are nearly
// equal): power steps on B restricted to the complement of the found vectors, shifted by |lambda_1|
// so that its largest algebraic eigenvalue dominates, must find nothing above the smallest found.
// Their Rayleigh quotient never exceeds that largest eigenvalue, so a value above is a miss.
bool none_missed(const Eigen::MatrixXd& B, const Eigen::VectorXd& values, const Eigen::MatrixXd& vectors) {
  const double shift = std::abs(values[0]);
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(B.rows(), 1.0, 2.0).array().sin();  // deterministic
  x -= vectors * (vectors.transpose() * x);
  if (x.norm() == 0) return true;
  x.normalize();
  double quotient = 0;
  for (int step = 0; step < 50; ++step) {
    Eigen::VectorXd y = B * x + shift * x;
    y -= vectors * (vectors.transpose() * y);
    quotient = x.dot(y) - shift;
    const double norm = y.norm();
    if (norm == 0) return true;
    x = y / norm;
  }
  return quotient <= values[values.size() - 1] + 1e-9 * std::abs(values[0]);
}
}  // namespace

CenteredEigen centered_top_eigenpairs(const Eigen::MatrixXd& D, int dims, const std::string& who) {
  if (dims < 1) throw Error(who + ": dims must be at least 1");
  if (D.rows() != D.cols()) throw Error(who + ": distance matrix must be square");
  if (!D.allFinite()) throw Error(who + ": distance matrix has non-finite entries");
  const Eigen::Index k = D.rows();
  // Squared, symmetrized distances with a zero diagonal.
  Eigen::MatrixXd B = 0.5 * (D + D.transpose());
  B.diagonal().setZero();
  B = B.array().square().matrix();
  CenteredEigen out;
  out.mean_squared = k > 0 ? Eigen::VectorXd(B.rowwise().mean()) : Eigen::VectorXd();
  // Double centering: B = -1/2 J Delta J.
  const double total_mean = k > 0 ? out.mean_squared.mean() : 0.0;
  for (Eigen::Index j = 0; j < k; ++j)
    for (Eigen::Index i = 0; i < k; ++i)
      B(i, j) = -0.5 * (B(i, j) - out.mean_squared[i] - out.mean_squared[j] + total_mean);
  out.values = Eigen::VectorXd::Zero(dims);
  out.vectors = Eigen::MatrixXd::Zero(k, dims);
  if (k == 0) return out;
  const int take = static_cast<int>(std::min<Eigen::Index>(dims, k));
  // Only the top few eigenpairs are used: Lanczos (Spectra) finds them in O(k^2) per iteration,
  // where the dense solver spends O(k^3) on all k (0.92 s against 0.005 s at k = 1000, 9.6 s
  // against 0.044 s at k = 2000). Small matrices, and the rare case where Lanczos does not
  // converge, take the dense solver.
  const int subspace = static_cast<int>(std::min<Eigen::Index>(k, std::max(2 * take + 1, 20)));
  if (k > 2 * subspace) {
    Spectra::DenseSymMatProd<double> product(B);
    Spectra::SymEigsSolver<Spectra::DenseSymMatProd<double>> eigs(product, take, subspace);
    eigs.init();
    eigs.compute(Spectra::SortRule::LargestAlge, 1000, 1e-12, Spectra::SortRule::LargestAlge);
    if (eigs.info() == Spectra::CompInfo::Successful && none_missed(B, eigs.eigenvalues(), eigs.eigenvectors())) {
      out.values.head(take) = eigs.eigenvalues();  // descending
      out.vectors.leftCols(take) = eigs.eigenvectors();
      normalize_column_signs(out.vectors);
      return out;
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(B);
  if (eig.info() != Eigen::Success) throw Error(who + ": eigensolver failed");
  // Eigen sorts ascending; take the largest ones.
  for (int c = 0; c < take; ++c) {
    out.values[c] = eig.eigenvalues()[k - 1 - c];
    out.vectors.col(c) = eig.eigenvectors().col(k - 1 - c);
  }
  normalize_column_signs(out.vectors);
  return out;
}

}  // namespace detail

Eigen::MatrixXd classical_mds(const Eigen::MatrixXd& D, int dims) {
  const detail::CenteredEigen e = detail::centered_top_eigenpairs(D, dims, "classical MDS");
  // Eigenvalues below this are rounding noise of a zero (or negative) eigenvalue.
  const double floor = 1e-12 * std::max(0.0, e.values.size() > 0 ? e.values[0] : 0.0);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(D.rows(), dims);
  for (int c = 0; c < dims; ++c)
    if (e.values[c] > floor && e.values[c] > 0) X.col(c) = std::sqrt(e.values[c]) * e.vectors.col(c);
  return X;
}

}  // namespace unfold::mds
