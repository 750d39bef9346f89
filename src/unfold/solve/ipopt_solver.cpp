#include "unfold/solve/ipopt_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cstdio>

#include "unfold/common/error.hpp"
#include "unfold/energy/tet_volume.hpp"

namespace unfold::solve {
namespace {

using energy::kTetEdgeVertices;

using Ipopt::Index;
using Ipopt::Number;

// Sparse layouts (all offsets in entries):
//  Hessian, lower triangle: vertex i's diagonal block at 6i (6 entries, a >= b), then edge e = (i < j)
//  as the full 3x3 block (rows of j, columns of i) at 6n + 9e.
//  Jacobian: centroid rows at 0 (3n), one-ring self blocks at 3n + 3i, one-ring neighbour blocks at
//  6n + 6e (+0: row i, columns of j; +3: row j, columns of i), tet rows at 6n + 6E + 12t.
// The log charge phi(I) has a dense Hessian (phi'' x x^T), so it gets an extra variable t = I
// (the last one, index 3n) with the equality t - |x|^2 / n = 0 (the last row, its 3n + 1 Jacobian
// entries after the tet rows) and objective phi(t): every Hessian entry stays sparse, plus one at
// (t, t) after the edge blocks.
class UnfoldingTnlp final : public Ipopt::TNLP {
 public:
  UnfoldingTnlp(const energy::UnfoldingProblem& p, const SolveOptions& o) : p_(p), o_(o) {
    n_ = p.num_vertices();
    e_ = p.num_edges();
    k_ = p.num_tets();
    moment_ = p.charge_form() == energy::ChargeForm::log;
    start_ = std::chrono::steady_clock::now();
  }

  SolveResult result;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = 3 * n_ + moment_;
    m = 3 + n_ + k_ + moment_;
    nnz_jac = 6 * n_ + 6 * e_ + 12 * k_ + (moment_ ? 3 * n_ + 1 : 0);
    nnz_h = 6 * n_ + 9 * e_ + moment_;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -2e19;
      x_u[i] = 2e19;
    }
    for (int c = 0; c < 3 + n_; ++c) g_l[c] = g_u[c] = 0.0;
    const Eigen::VectorXd& vol0 = p_.rest_tet_volumes();
    for (int t = 0; t < k_; ++t) {
      g_l[3 + n_ + t] = p_.epsilon() / vol0[t];
      g_u[3 + n_ + t] = 2e19;
    }
    if (moment_) g_l[m - 1] = g_u[m - 1] = 0.0;
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (init_z || init_lambda) return false;
    Eigen::Map<Eigen::VectorXd>(x, 3 * n_) = p_.rest_dofs();
    if (moment_) x[3 * n_] = p_.rest_dofs().squaredNorm() / n_;
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj) override {
    const Eigen::Map<const Eigen::VectorXd> X(x, 3 * n_);
    if (moment_ && !(x[3 * n_] > 0)) return false;
    obj = moment_ ? p_.charge_derivatives(x[3 * n_]).value + p_.spring_energy(X) : p_.energy(X);
    return std::isfinite(obj);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> X(x, 3 * n_);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(3 * n_);
    if (moment_) {
      p_.add_spring_gradient(X, 1.0, g);
      grad[3 * n_] = p_.charge_derivatives(x[3 * n_]).d1;
    } else {
      p_.add_energy_gradient(X, 1.0, g);
    }
    Eigen::Map<Eigen::VectorXd>(grad, 3 * n_) = g;
    return g.allFinite();
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> X(x, 3 * n_);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i = 0; i < n_; ++i) mean += X.segment<3>(3 * i);
    for (int c = 0; c < 3; ++c) g[c] = mean[c] / n_;
    const Eigen::VectorXd vol = p_.tet_volumes_of(X);
    const Eigen::VectorXd ring = energy::sum_over_one_rings(p_.tets(), vol, n_);
    const Eigen::VectorXd& l = p_.rest_one_ring_volumes();
    const Eigen::VectorXd& vol0 = p_.rest_tet_volumes();
    for (int i = 0; i < n_; ++i) g[3 + i] = ring[i] / l[i] - 1.0;
    for (int t = 0; t < k_; ++t) g[3 + n_ + t] = vol[t] / vol0[t];
    if (moment_) g[m - 1] = x[3 * n_] - X.squaredNorm() / n_;
    return vol.allFinite();
  }

  bool eval_jac_g(Index, const Number* x, bool, Index m, Index nele, Index* iRow, Index* jCol, Number* values) override {
    const Eigen::MatrixXi& T = p_.tets();
    const Eigen::MatrixXi& E = p_.edges();
    if (values == nullptr) {
      Index s = 0;
      for (int i = 0; i < n_; ++i)
        for (int c = 0; c < 3; ++c, ++s) iRow[s] = c, jCol[s] = 3 * i + c;
      for (int i = 0; i < n_; ++i)
        for (int c = 0; c < 3; ++c, ++s) iRow[s] = 3 + i, jCol[s] = 3 * i + c;
      for (int e = 0; e < e_; ++e) {
        const int i = E(e, 0), j = E(e, 1);
        for (int c = 0; c < 3; ++c, ++s) iRow[s] = 3 + i, jCol[s] = 3 * j + c;
        for (int c = 0; c < 3; ++c, ++s) iRow[s] = 3 + j, jCol[s] = 3 * i + c;
      }
      for (int t = 0; t < k_; ++t)
        for (int q = 0; q < 4; ++q)
          for (int c = 0; c < 3; ++c, ++s) iRow[s] = 3 + n_ + t, jCol[s] = 3 * T(t, q) + c;
      if (moment_)
        for (int d = 0; d <= 3 * n_; ++d, ++s) iRow[s] = m - 1, jCol[s] = d;
      return s == nele;
    }
    const Eigen::Map<const Eigen::VectorXd> X(x, 3 * n_);
    Eigen::Map<Eigen::VectorXd> J(values, nele);
    J.setZero();
    J.head(3 * n_).setConstant(1.0 / n_);
    const Eigen::VectorXd& l = p_.rest_one_ring_volumes();
    const Eigen::VectorXd& vol0 = p_.rest_tet_volumes();
    const Eigen::MatrixXi& TE = p_.tet_edges();
    const Index tet_offset = 6 * n_ + 6 * e_;
    for (int t = 0; t < k_; ++t) {
      const Eigen::Matrix<double, 12, 1> g = energy::tet_volume_gradient(
          X.segment<3>(3 * T(t, 0)), X.segment<3>(3 * T(t, 1)), X.segment<3>(3 * T(t, 2)), X.segment<3>(3 * T(t, 3)));
      J.segment<12>(tet_offset + 12 * t) = g / vol0[t];
      for (int q = 0; q < 4; ++q) {  // row T(q) gets every vertex's gradient / l_q
        const int row = T(t, q);
        J.segment<3>(3 * n_ + 3 * row) += g.segment<3>(3 * q) / l[row];
      }
      for (int e = 0; e < 6; ++e) {
        const int a = kTetEdgeVertices[e][0], b = kTetEdgeVertices[e][1];
        const int edge = TE(t, e);
        const Index base = 6 * n_ + 6 * edge;
        // slot +0: row E(edge,0), columns of E(edge,1); slot +3: row E(edge,1), columns of E(edge,0).
        const bool a_is_small = T(t, a) == E(edge, 0);
        const int small = a_is_small ? a : b, large = a_is_small ? b : a;
        J.segment<3>(base) += g.segment<3>(3 * large) / l[T(t, small)];
        J.segment<3>(base + 3) += g.segment<3>(3 * small) / l[T(t, large)];
      }
    }
    if (moment_) {
      const Index moment_offset = tet_offset + 12 * k_;
      J.segment(moment_offset, 3 * n_) = (-2.0 / n_) * X;
      J[moment_offset + 3 * n_] = 1.0;
    }
    return J.allFinite();
  }

  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index m, const Number* lambda, bool, Index nele,
              Index* iRow, Index* jCol, Number* values) override {
    const Eigen::MatrixXi& T = p_.tets();
    const Eigen::MatrixXi& E = p_.edges();
    if (values == nullptr) {
      Index s = 0;
      for (int i = 0; i < n_; ++i)
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b <= a; ++b, ++s) iRow[s] = 3 * i + a, jCol[s] = 3 * i + b;
      for (int e = 0; e < e_; ++e)
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b, ++s) iRow[s] = 3 * E(e, 1) + a, jCol[s] = 3 * E(e, 0) + b;
      if (moment_) iRow[s] = jCol[s] = 3 * n_, ++s;
      return s == nele;
    }
    const Eigen::Map<const Eigen::VectorXd> X(x, 3 * n_);
    Eigen::Map<Eigen::VectorXd> H(values, nele);
    H.setZero();
    // Charge: -(obj_factor / n) I; for the log charge phi''(t) at (t, t) and the moment
    // equality's curvature -(2 lambda / n) I instead.
    const double charge_diagonal = moment_ ? -2.0 * lambda[m - 1] / n_ : -obj_factor / n_;
    for (int i = 0; i < n_; ++i)
      for (int a = 0; a < 3; ++a) H[6 * i + a * (a + 1) / 2 + a] = charge_diagonal;
    if (moment_) H[nele - 1] = obj_factor * p_.charge_derivatives(x[3 * n_]).d2;
    // Edge springs: K on both diagonal blocks, -K off the diagonal.
    for (int e = 0; e < e_; ++e) {
      const int i = E(e, 0), j = E(e, 1);
      const Eigen::Matrix3d K = p_.spring_hessian_block(e, X, obj_factor);
      add_diagonal_block(H, i, K);
      add_diagonal_block(H, j, K);
      add_edge_block(H, e, -K);  // symmetric, so orientation does not matter
    }
    // Constraints: each tet's volume Hessian, weighted by its own multiplier and its vertices' rings.
    const Eigen::VectorXd& l = p_.rest_one_ring_volumes();
    const Eigen::VectorXd& vol0 = p_.rest_tet_volumes();
    const Eigen::MatrixXi& TE = p_.tet_edges();
    for (int t = 0; t < k_; ++t) {
      double mu = lambda[3 + n_ + t] / vol0[t];
      for (int q = 0; q < 4; ++q) mu += lambda[3 + T(t, q)] / l[T(t, q)];
      if (mu == 0) continue;
      const Eigen::Matrix<double, 12, 12> Hv = energy::tet_volume_hessian(
          X.segment<3>(3 * T(t, 0)), X.segment<3>(3 * T(t, 1)), X.segment<3>(3 * T(t, 2)), X.segment<3>(3 * T(t, 3)));
      for (int e = 0; e < 6; ++e) {
        const int a = kTetEdgeVertices[e][0], b = kTetEdgeVertices[e][1];
        // Stored block has rows of the larger global index.
        const bool b_is_large = T(t, b) > T(t, a);
        const int row = b_is_large ? b : a, col = b_is_large ? a : b;
        add_edge_block(H, TE(t, e), mu * Hv.block<3, 3>(3 * row, 3 * col));
      }
    }
    return H.allFinite();
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj, Number inf_pr, Number inf_du, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    IterationInfo info;
    info.iteration = iter;
    info.energy = obj;
    info.constraint_violation = inf_pr;
    info.optimality = inf_du;
    info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    return o_.on_iteration ? o_.on_iteration(info) : true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    result.x = Eigen::Map<const Eigen::VectorXd>(x, 3 * n_);
    result.energy_final = obj;
    result.converged = status == Ipopt::SUCCESS;
    result.status = status_name(status);
  }

 private:
  static std::string status_name(Ipopt::SolverReturn s) {
    switch (s) {
      case Ipopt::SUCCESS: return "optimal solution found";
      case Ipopt::MAXITER_EXCEEDED: return "maximum number of iterations exceeded";
      case Ipopt::CPUTIME_EXCEEDED: return "time limit exceeded";
      case Ipopt::STOP_AT_TINY_STEP: return "stopped at tiny step";
      case Ipopt::STOP_AT_ACCEPTABLE_POINT: return "stopped at acceptable point";
      case Ipopt::LOCAL_INFEASIBILITY: return "converged to a locally infeasible point";
      case Ipopt::USER_REQUESTED_STOP: return "stopped by request";
      case Ipopt::DIVERGING_ITERATES: return "iterates diverging";
      case Ipopt::RESTORATION_FAILURE: return "restoration phase failed";
      case Ipopt::ERROR_IN_STEP_COMPUTATION: return "error in step computation";
      case Ipopt::INVALID_NUMBER_DETECTED: return "invalid number detected";
      default: return fmt::format("ipopt status {}", static_cast<int>(s));
    }
  }
  void add_diagonal_block(Eigen::Map<Eigen::VectorXd>& H, int i, const Eigen::Matrix3d& K) const {
    Index s = 6 * i;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b <= a; ++b, ++s) H[s] += K(a, b);
  }
  void add_edge_block(Eigen::Map<Eigen::VectorXd>& H, int e, const Eigen::Matrix3d& K) const {
    Index s = 6 * n_ + 9 * e;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b, ++s) H[s] += K(a, b);
  }

  const energy::UnfoldingProblem& p_;
  const SolveOptions& o_;
  int n_, e_, k_;
  bool moment_ = false;  // the log charge's extra variable and row
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

SolveResult solve_with_ipopt(const energy::UnfoldingProblem& problem, const SolveOptions& options) {
  // The adapter hands Ipopt Eq. 4's terms only: solving a problem with these terms set would
  // minimize another energy than problem.energy() without a word.
  if (problem.region_charge().active()) throw Error("solve_with_ipopt: the region charge needs the Newton solver");
  if (problem.pose_guide().active()) throw Error("solve_with_ipopt: the pose guide needs the Newton solver");
  Ipopt::SmartPtr<UnfoldingTnlp> tnlp = new UnfoldingTnlp(problem, options);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  // Ipopt's console journal writes to stdout, which is the caller's data: its log (-v -v) goes to
  // a journal on stderr instead, at the console's print level 5.
  app->Options()->SetIntegerValue("print_level", 0);
  if (options.verbosity >= 2) app->Jnlst()->AddFileJournal("unfold-stderr", "stderr", Ipopt::J_ITERSUMMARY);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("tol", options.optimality_tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  app->Options()->SetNumericValue("acceptable_constr_viol_tol", options.constraint_tolerance);
  // Per-dof energy gradients are O(1/n): scale the objective so tolerances mean the same at any n.
  app->Options()->SetNumericValue("obj_scaling_factor", problem.num_vertices());
  // Eq. 6 is vol > eps: do not let Ipopt relax the bound (its default relaxes by 1e-8 absolute,
  // which for large tets is a sizeable fraction of eps / vol0).
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetStringValue("linear_solver", "mumps");
  // 5 asks for METIS, which Debian's sequential MUMPS lacks: it falls back to SCOTCH, still 3x
  // faster than the default here (FACTS.md). QAMD, the Newton solver's ordering, was slower for
  // Ipopt's larger KKT matrix (gen-9k: 5.7 s against 4.8 s, set through an ipopt.opt file).
  app->Options()->SetIntegerValue("mumps_pivot_order", 5);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw Error("ipopt failed to initialize");
  const auto start = std::chrono::steady_clock::now();
  tnlp->result.energy_initial = problem.energy(problem.rest_dofs());
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(tnlp);
  SolveResult result = tnlp->result;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.iterations = IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
  if (result.x.size() == 0) {
    result.x = problem.rest_dofs();
    result.converged = false;
    result.status = fmt::format("ipopt returned status {}", static_cast<int>(status));
  }
  return result;
}

}  // namespace unfold::solve

namespace unfold::solve::detail {

DenseDerivatives ipopt_derivatives_dense(const energy::UnfoldingProblem& problem, const Eigen::VectorXd& x,
                                         double obj_factor, const Eigen::VectorXd& lambda) {
  SolveOptions options;
  UnfoldingTnlp tnlp(problem, options);
  Index n, m, nnz_j, nnz_h;
  Ipopt::TNLP::IndexStyleEnum style;
  tnlp.get_nlp_info(n, m, nnz_j, nnz_h, style);
  if (x.size() != n) throw Error(fmt::format("x has {} entries, the NLP has {} variables", x.size(), n));
  if (lambda.size() != m) throw Error("lambda has the wrong size");
  DenseDerivatives d;
  tnlp.eval_f(n, x.data(), true, d.objective);
  d.gradient.resize(n);
  tnlp.eval_grad_f(n, x.data(), true, d.gradient.data());
  d.constraints.resize(m);
  tnlp.eval_g(n, x.data(), true, m, d.constraints.data());
  std::vector<Index> rows(nnz_j), cols(nnz_j);
  std::vector<Number> values(nnz_j);
  tnlp.eval_jac_g(n, nullptr, true, m, nnz_j, rows.data(), cols.data(), nullptr);
  tnlp.eval_jac_g(n, x.data(), true, m, nnz_j, nullptr, nullptr, values.data());
  d.jacobian = Eigen::MatrixXd::Zero(m, n);
  for (Index s = 0; s < nnz_j; ++s) d.jacobian(rows[s], cols[s]) += values[s];
  rows.resize(nnz_h);
  cols.resize(nnz_h);
  values.resize(nnz_h);
  tnlp.eval_h(n, nullptr, true, obj_factor, m, lambda.data(), true, nnz_h, rows.data(), cols.data(), nullptr);
  tnlp.eval_h(n, x.data(), true, obj_factor, m, lambda.data(), true, nnz_h, nullptr, nullptr, values.data());
  d.hessian = Eigen::MatrixXd::Zero(n, n);
  for (Index s = 0; s < nnz_h; ++s) {
    if (rows[s] < cols[s]) throw Error("hessian entry above the diagonal");
    d.hessian(rows[s], cols[s]) += values[s];
    if (rows[s] != cols[s]) d.hessian(cols[s], rows[s]) += values[s];
  }
  return d;
}

}  // namespace unfold::solve::detail
