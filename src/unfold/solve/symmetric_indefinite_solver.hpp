#pragma once
// Sparse symmetric indefinite LDL^T (MUMPS, multifrontal, QAMD or METIS ordering) whose symbolic
// analysis is computed once for a fixed pattern and reused for every numeric factorization.
// Reports the inertia, which interior-point methods need to tell a descent step from a saddle.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace unfold::solve {

class SymmetricIndefiniteSolver {
 public:
  /// Analyses the pattern of an n x n symmetric matrix given by the entries (rows[s], cols[s])
  /// of one triangle, 0-based, each position at most once. Unknowns block_size k .. k + block_size - 1
  /// belong together (a vertex's): METIS' order keeps them adjacent and is computed on the
  /// n / block_size blocks' graph (less work, and a better order for the Newton matrix).
  SymmetricIndefiniteSolver(int n, const std::vector<int>& rows, const std::vector<int>& cols, int block_size = 1);
  ~SymmetricIndefiniteSolver();
  SymmetricIndefiniteSolver(const SymmetricIndefiniteSolver&) = delete;
  SymmetricIndefiniteSolver& operator=(const SymmetricIndefiniteSolver&) = delete;

  /// Numeric factorization of the values (one per pattern entry, in pattern order). False if the
  /// matrix is numerically singular; the factor is then unusable until the next successful call.
  /// Throws unfold::Error on a MUMPS failure (out of memory among them) or when its working space
  /// cannot be grown enough.
  bool factorize(const std::vector<double>& values);
  /// Fill-reducing ordering the analysis used: "QAMD" or "METIS", whichever predicts fewer flops
  /// (read back from MUMPS, which falls back silently when an ordering is not built in, so also
  /// "AMD", "AMF", "SCOTCH", "PORD", "METIS (MUMPS')" or "unknown (N)").
  std::string ordering() const;
  /// One line on the analysis: the ordering kept and both candidates' predicted flops.
  const std::string& analysis() const;
  /// Number of negative eigenvalues of the last factorized matrix.
  int negative_eigenvalues() const;
  /// x = A^{-1} b (both n) with the last factorization; throws unfold::Error when the last
  /// factorize() failed (its factor is gone) or none was made.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// X = A^{-1} B for all columns of B (n x r) in one pass over the factor, several times faster
  /// than r single solves.
  Eigen::MatrixXd solve_columns(const Eigen::MatrixXd& B) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace unfold::solve
