#include "unfold/solve/symmetric_indefinite_solver.hpp"

#include <dmumps_c.h>
#include <fmt/format.h>
#include <metis.h>

#include <algorithm>

#include "unfold/common/error.hpp"

namespace unfold::solve {
namespace {
constexpr int kJobInit = -1, kJobEnd = -2, kJobAnalyse = 1, kJobFactorize = 2, kJobSolve = 3;
constexpr int kUseCommWorld = -987654;  // MUMPS' Fortran MPI_COMM_WORLD handle (sequential build)
constexpr int kOrderingUser = 1, kOrderingQamd = 6;  // ICNTL(7) / INFOG(7) values

// METIS nested dissection of the graph whose nodes are the blocks of block_size consecutive
// unknowns, expanded to the unknowns (a block's stay together, in order): MUMPS' PERM_IN, 1-based
// (perm_in[i] = position of unknown i). Empty if METIS fails or there is nothing to dissect.
std::vector<MUMPS_INT> blockwise_metis_order(int n, const std::vector<int>& rows, const std::vector<int>& cols,
                                             int block_size) {
  const int blocks = n / block_size;
  std::vector<std::vector<idx_t>> adjacent(blocks);
  for (size_t s = 0; s < rows.size(); ++s) {
    const int a = rows[s] / block_size, b = cols[s] / block_size;
    if (a == b) continue;
    adjacent[a].push_back(b);
    adjacent[b].push_back(a);
  }
  std::vector<idx_t> xadj(blocks + 1, 0), adjncy;
  for (int a = 0; a < blocks; ++a) {
    std::sort(adjacent[a].begin(), adjacent[a].end());
    adjacent[a].erase(std::unique(adjacent[a].begin(), adjacent[a].end()), adjacent[a].end());
    adjncy.insert(adjncy.end(), adjacent[a].begin(), adjacent[a].end());
    xadj[a + 1] = static_cast<idx_t>(adjncy.size());
  }
  if (adjncy.empty()) return {};  // no off-diagonal blocks (METIS wants a graph with edges)
  idx_t nodes = blocks;
  std::vector<idx_t> perm(blocks), iperm(blocks);
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);  // a fixed seed: the same pattern gets the same order
  if (METIS_NodeND(&nodes, xadj.data(), adjncy.data(), nullptr, options, perm.data(), iperm.data()) != METIS_OK)
    return {};
  std::vector<MUMPS_INT> perm_in(n);
  for (int i = 0; i < n; ++i) perm_in[i] = static_cast<MUMPS_INT>(iperm[i / block_size] * block_size + i % block_size + 1);
  return perm_in;
}
// The error of a failed MUMPS phase (INFOG(1) < 0), saying in words the one cause a user can act
// on: -5 and -7 (analysis) and -13 (factorization, solve) are failed allocations.
Error mumps_failure(const char* phase, int info) {
  const bool out_of_memory = info == -5 || info == -7 || info == -13;
  return Error(fmt::format("MUMPS {} failed{} (INFOG(1) = {})", phase, out_of_memory ? ": out of memory" : "", info));
}
}  // namespace

struct SymmetricIndefiniteSolver::Impl {
  mutable DMUMPS_STRUC_C id{};
  std::vector<MUMPS_INT> irn, jcn;
  std::vector<double> values;
  bool factorized = false;
  bool initialized = false;  // MUMPS instance started: ended here, also when the constructor throws
  std::string analysis;  // which ordering, and why
  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (initialized) run(kJobEnd);
  }
  // MUMPS uses 1-based Fortran indices for its control arrays.
  MUMPS_INT& icntl(int k) { return id.icntl[k - 1]; }
  void run(int job) const {
    id.job = job;
    dmumps_c(&id);
  }
};

SymmetricIndefiniteSolver::SymmetricIndefiniteSolver(int n, const std::vector<int>& rows, const std::vector<int>& cols,
                                                     int block_size)
    : impl_(std::make_unique<Impl>()) {
  if (rows.size() != cols.size()) throw Error("symmetric solver: pattern rows and columns differ in length");
  if (block_size < 1 || n % block_size != 0) throw Error("symmetric solver: the blocks do not divide the unknowns");
  Impl& m = *impl_;
  m.id.sym = 2;  // general symmetric (indefinite), LDL^T with pivoting
  m.id.par = 1;
  m.id.comm_fortran = kUseCommWorld;
  m.run(kJobInit);
  if (m.id.infog[0] < 0) throw mumps_failure("initialization", m.id.infog[0]);
  m.initialized = true;
  m.icntl(1) = -1;  // no error, diagnostic, global or statistics output
  m.icntl(2) = -1;
  m.icntl(3) = -1;
  m.icntl(4) = 0;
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
  // The ordering: QAMD (MUMPS' approximate minimum degree with quasi-dense rows) or METIS'
  // nested dissection of the block graph (computed here and passed in), whichever the analysis
  // predicts the fewer flops for. Debian's sequential MUMPS has no METIS: ICNTL(7) = 5 fell back
  // to SCOTCH (INFOG(7) = 3), whose orders differ from run to run on the same pattern (2.6-2.9e9
  // flops on SCAPE mesh000's Newton matrix), so the same input gave other iterates; both orders
  // here are deterministic. Mean factorization seconds of the Newton matrix (first 5 iterations),
  // SCOTCH / QAMD / PORD / METIS on the vertex graph: SCAPE mesh000 at TetGen -pY 0.42 / 0.35 /
  // 0.34 / 0.36, at quality 2 0.79 / 0.73 / 0.68 / 0.64; a generated 47K-tet -pY mesh 0.46 / 0.33
  // / 0.39 / 0.36, its 34K-tet quality mesh 0.44 / 0.53 / 0.35 / 0.40; McGill b60 at quality 2
  // 0.70 / 0.66 / 0.56 / 0.57, at the index settings (3,000 vertices) 0.077 / 0.039 / 0.042 /
  // 0.040. Minimum degree wins on -pY meshes (every vertex on the surface), nested dissection on
  // quality meshes, and in all six the predicted flops picked the faster of the two. PORD aborts
  // the process on tiny graphs ("no valid number of stages in multisector").
  auto analyse = [&](const std::vector<MUMPS_INT>& order) {
    m.icntl(7) = order.empty() ? kOrderingQamd : kOrderingUser;
    m.id.perm_in = order.empty() ? nullptr : const_cast<MUMPS_INT*>(order.data());
    m.run(kJobAnalyse);
    m.id.perm_in = nullptr;  // read by the analysis only
    if (m.id.infog[0] < 0) throw mumps_failure("analysis", m.id.infog[0]);
    return m.id.rinfog[0];  // RINFOG(1): predicted flops of the elimination
  };
  // METIS first: QAMD wins more often (every -pY mesh, the small quality meshes of indexing), and
  // the analysis that is kept must be the last one run.
  const std::vector<MUMPS_INT> metis = blockwise_metis_order(n, rows, cols, block_size);
  const double metis_flops = metis.empty() ? 0.0 : analyse(metis);
  const double qamd_flops = analyse({});
  if (!metis.empty() && metis_flops < qamd_flops) analyse(metis);
  m.analysis = metis.empty() ? fmt::format("QAMD, {:.3g} predicted flops (no METIS order)", qamd_flops)
                             : fmt::format("{}, predicted flops QAMD {:.3g}, METIS {:.3g}", ordering(), qamd_flops,
                                           metis_flops);
}

const std::string& SymmetricIndefiniteSolver::analysis() const { return impl_->analysis; }

std::string SymmetricIndefiniteSolver::ordering() const {
  switch (impl_->id.infog[6]) {  // INFOG(7): the ordering the analysis used
    case 0: return "AMD";
    case kOrderingUser: return "METIS";  // the only order passed in
    case 2: return "AMF";
    case 3: return "SCOTCH";
    case 4: return "PORD";
    case 5: return "METIS (MUMPS')";
    case kOrderingQamd: return "QAMD";
    default: return fmt::format("unknown ({})", impl_->id.infog[6]);
  }
}

SymmetricIndefiniteSolver::~SymmetricIndefiniteSolver() = default;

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
    if (info < 0) throw mumps_failure("factorization", info);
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
  if (m.id.infog[0] < 0) throw mumps_failure("solve", m.id.infog[0]);
  return X;
}

}  // namespace unfold::solve
