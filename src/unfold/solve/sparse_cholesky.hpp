#pragma once
// Sparse Cholesky (CHOLMOD supernodal LL^T) whose symbolic analysis is computed once for a
// fixed pattern and reused for every numeric factorization.
#include <Eigen/Sparse>
#include <memory>

namespace unfold::solve {

class SparseCholesky {
 public:
  /// Analyses the pattern of A (symmetric; only the lower triangle is read, compressed).
  explicit SparseCholesky(const Eigen::SparseMatrix<double>& A_lower);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /// Numeric factorization of a matrix with the analysed pattern. False if A is not positive
  /// definite (the factor is then unusable until the next successful call).
  bool factorize(const Eigen::SparseMatrix<double>& A_lower);
  /// x = A^{-1} b with the last successful factorization.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace unfold::solve
