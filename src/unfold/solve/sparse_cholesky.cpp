#include "unfold/solve/sparse_cholesky.hpp"

#include <cholmod.h>

#include "unfold/common/error.hpp"

namespace unfold::solve {

struct SparseCholesky::Impl {
  cholmod_common common{};
  cholmod_factor* factor = nullptr;
  Eigen::Index n = 0;
  bool ok = false;

  // A non-owning CHOLMOD view of an Eigen compressed column matrix (lower triangle).
  cholmod_sparse view(const Eigen::SparseMatrix<double>& A) {
    cholmod_sparse s{};
    s.nrow = A.rows();
    s.ncol = A.cols();
    s.nzmax = A.nonZeros();
    s.p = const_cast<int*>(A.outerIndexPtr());
    s.i = const_cast<int*>(A.innerIndexPtr());
    s.x = const_cast<double*>(A.valuePtr());
    s.stype = -1;
    s.itype = CHOLMOD_INT;
    s.xtype = CHOLMOD_REAL;
    s.dtype = CHOLMOD_DOUBLE;
    s.sorted = 1;
    s.packed = 1;
    return s;
  }
};

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& A) : impl_(std::make_unique<Impl>()) {
  if (!A.isCompressed()) throw Error("sparse cholesky needs a compressed matrix");
  cholmod_start(&impl_->common);
  impl_->common.supernodal = CHOLMOD_SUPERNODAL;
  impl_->common.print = 0;
  impl_->common.quick_return_if_not_posdef = 1;
  impl_->n = A.rows();
  cholmod_sparse s = impl_->view(A);
  impl_->factor = cholmod_analyze(&s, &impl_->common);
  if (!impl_->factor) throw Error("cholmod analysis failed");
}

SparseCholesky::~SparseCholesky() {
  if (impl_->factor) cholmod_free_factor(&impl_->factor, &impl_->common);
  cholmod_finish(&impl_->common);
}

bool SparseCholesky::factorize(const Eigen::SparseMatrix<double>& A) {
  cholmod_sparse s = impl_->view(A);
  cholmod_factorize(&s, impl_->factor, &impl_->common);
  impl_->ok = impl_->common.status == CHOLMOD_OK && impl_->factor->minor == static_cast<size_t>(impl_->n);
  return impl_->ok;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const {
  if (!impl_->ok) throw Error("sparse cholesky: solve without a valid factorization");
  cholmod_dense B{};
  B.nrow = b.size();
  B.ncol = 1;
  B.nzmax = b.size();
  B.d = b.size();
  B.x = const_cast<double*>(b.data());
  B.xtype = CHOLMOD_REAL;
  B.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* X = cholmod_solve(CHOLMOD_A, impl_->factor, &B, &impl_->common);
  Eigen::VectorXd x = Eigen::Map<Eigen::VectorXd>(static_cast<double*>(X->x), b.size());
  cholmod_free_dense(&X, &impl_->common);
  return x;
}

}  // namespace unfold::solve
