#include "unfold/solve/symmetric_indefinite_solver.hpp"

#include <dmumps_c.h>
#include <fmt/format.h>

#include "unfold/common/error.hpp"

namespace unfold::solve {
namespace {
constexpr int kJobInit = -1, kJobEnd = -2, kJobAnalyse = 1, kJobFactorize = 2, kJobSolve = 3;
constexpr int kUseCommWorld = -987654;  // MUMPS' Fortran MPI_COMM_WORLD handle (sequential build)
}  // namespace

struct SymmetricIndefiniteSolver::Impl {
  mutable DMUMPS_STRUC_C id{};
  std::vector<MUMPS_INT> irn, jcn;
  std::vector<double> values;
  bool factorized = false;
  // MUMPS uses 1-based Fortran indices for its control arrays.
  MUMPS_INT& icntl(int k) { return id.icntl[k - 1]; }
  void run(int job) const {
    id.job = job;
    dmumps_c(&id);
  }
};

SymmetricIndefiniteSolver::SymmetricIndefiniteSolver(int n, const std::vector<int>& rows, const std::vector<int>& cols)
    : impl_(std::make_unique<Impl>()) {
  if (rows.size() != cols.size()) throw Error("symmetric solver: pattern rows and columns differ in length");
  Impl& m = *impl_;
  m.id.sym = 2;  // general symmetric (indefinite), LDL^T with pivoting
  m.id.par = 1;
  m.id.comm_fortran = kUseCommWorld;
  m.run(kJobInit);
  m.icntl(1) = -1;  // no error, diagnostic, global or statistics output
  m.icntl(2) = -1;
  m.icntl(3) = -1;
  m.icntl(4) = 0;
  m.icntl(7) = 5;    // METIS ordering: several times faster than the default on tet meshes (FACTS.md)
  m.icntl(14) = 50;  // 50 % extra working space for delayed pivots
  // One OpenMP thread in MUMPS: its threads and OpenBLAS's fought over the 2 cores (4x slower).
  m.icntl(16) = 1;
  // No threshold pivoting: the matrices here are quasi-definite (positive definite Hessian block
  // once the inertia is right, small negative diagonal on the multiplier rows), for which any
  // symmetric order is stable; pivoting made factorizations 4x slower.
  m.id.cntl[0] = 0.0;
  m.icntl(10) = 0;  // no iterative refinement: relative residuals of 1e-7 are plenty for Newton steps, and
                    // refinement doubled the time of an iteration
  m.irn.resize(rows.size());
  m.jcn.resize(cols.size());
  for (size_t s = 0; s < rows.size(); ++s) {
    m.irn[s] = rows[s] + 1;
    m.jcn[s] = cols[s] + 1;
  }
  m.values.assign(rows.size(), 0.0);
  m.id.n = n;
  m.id.nnz = static_cast<MUMPS_INT8>(rows.size());
  m.id.irn = m.irn.data();
  m.id.jcn = m.jcn.data();
  m.id.a = m.values.data();
  m.run(kJobAnalyse);
  if (m.id.infog[0] < 0) throw Error(fmt::format("MUMPS analysis failed (INFOG(1) = {})", m.id.infog[0]));
}

SymmetricIndefiniteSolver::~SymmetricIndefiniteSolver() { impl_->run(kJobEnd); }

bool SymmetricIndefiniteSolver::factorize(const std::vector<double>& values) {
  Impl& m = *impl_;
  if (values.size() != m.values.size()) throw Error("symmetric solver: wrong number of values");
  m.values = values;
  m.id.a = m.values.data();
  for (int attempt = 0; attempt < 4; ++attempt) {
    m.run(kJobFactorize);
    const int info = m.id.infog[0];
    if (info == -8 || info == -9) {  // working space too small for the pivots this matrix needed
      m.icntl(14) *= 2;
      continue;
    }
    m.factorized = info >= 0;
    if (info == -10) return false;  // numerically singular
    if (info < 0) throw Error(fmt::format("MUMPS factorization failed (INFOG(1) = {})", info));
    return true;
  }
  throw Error("MUMPS factorization ran out of working space");
}

int SymmetricIndefiniteSolver::negative_eigenvalues() const { return impl_->id.infog[11]; }

Eigen::VectorXd SymmetricIndefiniteSolver::solve(const Eigen::VectorXd& b) const {
  return solve_columns(Eigen::MatrixXd(b)).col(0);
}

Eigen::MatrixXd SymmetricIndefiniteSolver::solve_columns(const Eigen::MatrixXd& B) const {
  const Impl& m = *impl_;
  if (!m.factorized) throw Error("symmetric solver: solve before a successful factorization");
  if (B.rows() != m.id.n) throw Error("symmetric solver: right-hand side has the wrong number of rows");
  Eigen::MatrixXd X = B;  // column-major: MUMPS' dense right-hand-side layout
  if (X.cols() == 0) return X;
  m.id.rhs = X.data();
  m.id.nrhs = static_cast<MUMPS_INT>(X.cols());
  m.id.lrhs = static_cast<MUMPS_INT>(X.rows());
  m.run(kJobSolve);
  if (m.id.infog[0] < 0) throw Error(fmt::format("MUMPS solve failed (INFOG(1) = {})", m.id.infog[0]));
  return X;
}

}  // namespace unfold::solve
