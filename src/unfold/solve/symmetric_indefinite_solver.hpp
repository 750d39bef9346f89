#pragma once
// Sparse symmetric indefinite LDL^T (MUMPS, multifrontal with METIS ordering) whose symbolic
// analysis is computed once for a fixed pattern and reused for every numeric factorization.
// Reports the inertia, which interior-point methods need to tell a descent step from a saddle.
#include <Eigen/Core>
#include <memory>
#include <vector>

namespace unfold::solve {

class SymmetricIndefiniteSolver {
 public:
  /// Analyses the pattern of an n x n symmetric matrix given by the entries (rows[s], cols[s])
  /// of one triangle, 0-based, each position at most once.
  SymmetricIndefiniteSolver(int n, const std::vector<int>& rows, const std::vector<int>& cols);
  ~SymmetricIndefiniteSolver();
  SymmetricIndefiniteSolver(const SymmetricIndefiniteSolver&) = delete;
  SymmetricIndefiniteSolver& operator=(const SymmetricIndefiniteSolver&) = delete;

  /// Numeric factorization of the values (one per pattern entry, in pattern order). False if the
  /// matrix is numerically singular; the factor is then unusable until the next successful call.
  bool factorize(const std::vector<double>& values);
  /// Number of negative eigenvalues of the last factorized matrix.
  int negative_eigenvalues() const;
  /// x = A^{-1} b with the last successful factorization.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// X = A^{-1} B for all columns of B (n x r) in one pass over the factor, several times faster
  /// than r single solves.
  Eigen::MatrixXd solve_columns(const Eigen::MatrixXd& B) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace unfold::solve
