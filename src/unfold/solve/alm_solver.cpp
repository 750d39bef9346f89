#include "unfold/solve/alm_solver.hpp"

#include <fmt/format.h>

#include <Eigen/Sparse>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>

#include "unfold/energy/tet_volume.hpp"
#include "unfold/solve/sparse_cholesky.hpp"

namespace unfold::solve {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Everything the augmented Lagrangian needs at one point.
struct Evaluation {
  double phi = kInf;       // E + lambda.c + rho/2 |c|^2 + barrier
  double energy = 0;       // Eq. 4
  Eigen::VectorXd grad;    // gradient of phi
  Eigen::VectorXd c;       // ring_i / l_i - 1
  Eigen::VectorXd vol;     // tet volumes
  bool feasible = false;   // every tet above eps
};

class AlmSolver {
 public:
  AlmSolver(const energy::UnfoldingProblem& p, const SolveOptions& o) : p_(p), o_(o) {
    n_ = p.num_vertices();
    k_ = p.num_tets();
    T_ = p.tets();
    // Barrier weight of a tet: its share of the rest volume, so the barrier is resolution-free.
    beta_ = p.rest_tet_volumes() / p.rest_tet_volumes().sum();
    build_pattern();
  }

  // For derivative tests: the merit function at given multipliers and weights.
  std::pair<double, Eigen::VectorXd> merit(const Eigen::VectorXd& x, const Eigen::VectorXd& lambda, double rho,
                                           double mu) {
    lambda_ = lambda;
    rho_ = rho;
    mu_ = mu;
    Evaluation ev = evaluate(x);
    return {ev.phi, ev.grad};
  }

  SolveResult run() {
    const auto start = Clock::now();
    SolveResult result;
    Eigen::VectorXd x = p_.rest_dofs();
    lambda_ = Eigen::VectorXd::Zero(n_);
    const double alpha_eff = p_.edge_weights().sum();  // sum_e w_e ~ kappa alpha * <1/r^2>
    rho_ = 1e3 / n_;
    (void)alpha_eff;
    mu_ = 1e-6 / n_;
    result.energy_initial = p_.energy(x);
    Evaluation ev = evaluate(x);
    int total = 0;
    const int max_total = std::max(1, o_.max_iterations) * 20;
    double last_violation = ev.c.cwiseAbs().maxCoeff();
    bool converged = false;
    std::string status = "maximum number of iterations exceeded";
    for (int outer = 0; outer < 60 && total < max_total; ++outer) {
      factorize_preconditioner(x, ev);
      const double inner_tol = std::max(o_.optimality_tolerance, 1e-2 * std::pow(0.1, outer));
      total += minimize_inner(x, ev, inner_tol, max_total - total, start);
      // Multiplier update (first-order), then tighten the penalty if the violation stalls.
      lambda_ += rho_ * ev.c;
      const double violation = ev.c.cwiseAbs().maxCoeff();
      mu_ = std::max(mu_ * 0.1, 1e-12 / n_);
      ev = evaluate(x);
      const double opt = optimality(ev);
      if (o_.verbosity >= 1)
        std::fprintf(stderr, "alm outer %2d  inner %5d  E %.10g  viol %.2e  opt %.2e  rho %.2e  %.1fs\n", outer, total,
                     ev.energy, violation, opt, rho_, seconds(start));
      if (violation <= o_.constraint_tolerance && opt <= o_.optimality_tolerance) {
        converged = true;
        status = "optimal solution found";
        break;
      }
      if (violation > 0.25 * last_violation) rho_ *= 10;
      last_violation = violation;
      ev = evaluate(x);  // the merit function changed with lambda, rho and mu
    }
    result.x = x;
    result.converged = converged;
    result.status = status;
    result.iterations = total;
    result.energy_final = p_.energy(x);
    result.seconds = seconds(start);
    return result;
  }

 private:
  static double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

  // First-order optimality in Ipopt's terms: the objective scaled by n, divided by the
  // multiplier-size scaling s_d = max(1, mean |multiplier| / 100).
  double optimality(const Evaluation& ev) const {
    const double mean_multiplier = n_ * (lambda_.cwiseAbs().sum()) / (3.0 * n_ + n_ + k_);
    const double s_d = std::max(1.0, mean_multiplier / 100.0);
    return n_ * ev.grad.cwiseAbs().maxCoeff() / s_d;
  }

  // Every term but the charge is translation invariant and the centroid is fixed at 0 (the
  // Ipopt formulation's 3 linear equalities): steps and gradients live in the zero-mean space.
  static void remove_translation(Eigen::VectorXd& v) {
    Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>> m(v.data(), 3, v.size() / 3);
    m.colwise() -= m.rowwise().mean();
  }

  Evaluation evaluate(const Eigen::VectorXd& x) const {
    Evaluation ev;
    ev.vol = p_.tet_volumes_of(x);
    const double eps = p_.epsilon();
    if ((ev.vol.array() <= eps).any()) return ev;
    ev.feasible = true;
    const Eigen::VectorXd& l = p_.rest_one_ring_volumes();
    const Eigen::VectorXd& vol0 = p_.rest_tet_volumes();
    const Eigen::VectorXd ring = energy::sum_over_one_rings(T_, ev.vol, n_);
    ev.c = ring.array() / l.array() - 1.0;
    ev.energy = p_.energy(x);
    double barrier = 0;
    for (int t = 0; t < k_; ++t) barrier -= beta_[t] * std::log((ev.vol[t] - eps) / (vol0[t] - eps));
    ev.phi = ev.energy + lambda_.dot(ev.c) + 0.5 * rho_ * ev.c.squaredNorm() + mu_ * barrier;
    ev.grad = Eigen::VectorXd::Zero(3 * n_);
    p_.add_energy_gradient(x, 1.0, ev.grad);
    const Eigen::VectorXd multiplier = (lambda_ + rho_ * ev.c).cwiseQuotient(l);
    for (int t = 0; t < k_; ++t) {
      double a = -mu_ * beta_[t] / (ev.vol[t] - eps);
      for (int q = 0; q < 4; ++q) a += multiplier[T_(t, q)];
      const Eigen::Matrix<double, 12, 1> g = energy::tet_volume_gradient(
          x.segment<3>(3 * T_(t, 0)), x.segment<3>(3 * T_(t, 1)), x.segment<3>(3 * T_(t, 2)), x.segment<3>(3 * T_(t, 3)));
      for (int q = 0; q < 4; ++q) ev.grad.segment<3>(3 * T_(t, q)) += a * g.segment<3>(3 * q);
    }
    remove_translation(ev.grad);
    return ev;
  }

  // Preconditioner pattern: full 3x3 blocks for every vertex and every tet edge (lower triangle).
  void build_pattern() {
    const Eigen::MatrixXi& E = p_.edges();
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(6 * n_ + 9 * E.rows());
    for (int i = 0; i < n_; ++i)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b <= a; ++b) trip.emplace_back(3 * i + a, 3 * i + b, 1.0);
    for (Eigen::Index e = 0; e < E.rows(); ++e)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) trip.emplace_back(3 * E(e, 1) + a, 3 * E(e, 0) + b, 1.0);
    M_.resize(3 * n_, 3 * n_);
    M_.setFromTriplets(trip.begin(), trip.end());
    M_.makeCompressed();
    // Slot of (row, col) in valuePtr for fast numeric assembly.
    diag_slot_.resize(6 * n_);
    edge_slot_.resize(9 * E.rows());
    auto slot = [this](int r, int c) {
      const int* begin = M_.innerIndexPtr() + M_.outerIndexPtr()[c];
      const int* end = M_.innerIndexPtr() + M_.outerIndexPtr()[c + 1];
      return static_cast<int>(std::lower_bound(begin, end, r) - M_.innerIndexPtr());
    };
    for (int i = 0, s = 0; i < n_; ++i)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b <= a; ++b) diag_slot_[s++] = slot(3 * i + a, 3 * i + b);
    for (Eigen::Index e = 0, s = 0; e < E.rows(); ++e)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) edge_slot_[s++] = slot(3 * E(e, 1) + a, 3 * E(e, 0) + b);
    cholesky_ = std::make_unique<SparseCholesky>(M_);
  }

  void add_block(int i, int j, int edge, const Eigen::Matrix3d& K) {
    double* v = M_.valuePtr();
    if (i == j) {
      for (int a = 0, s = 6 * i; a < 3; ++a)
        for (int b = 0; b <= a; ++b) v[diag_slot_[s++]] += K(a, b);
    } else {  // stored block has the rows of the larger vertex
      const bool i_large = i > j;
      for (int a = 0, s = 9 * edge; a < 3; ++a)
        for (int b = 0; b < 3; ++b) v[edge_slot_[s++]] += i_large ? K(a, b) : K(b, a);
    }
  }

  // M = isotropic spring stiffness + rho * per-tet Gauss-Newton volume term + barrier curvature.
  void factorize_preconditioner(const Eigen::VectorXd& x, const Evaluation& ev) {
    Eigen::Map<Eigen::VectorXd>(M_.valuePtr(), M_.nonZeros()).setZero();
    const Eigen::MatrixXi& E = p_.edges();
    const Eigen::VectorXd& w = p_.edge_weights();
    for (Eigen::Index e = 0; e < E.rows(); ++e) {
      const Eigen::Matrix3d K = w[e] * Eigen::Matrix3d::Identity();
      add_block(E(e, 0), E(e, 0), -1, K);
      add_block(E(e, 1), E(e, 1), -1, K);
      add_block(E(e, 1), E(e, 0), static_cast<int>(e), -K);
    }
    const Eigen::VectorXd& l = p_.rest_one_ring_volumes();
    const Eigen::MatrixXi& TE = p_.tet_edges();
    constexpr int kEdgeVertices[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    const double eps = p_.epsilon();
    for (int t = 0; t < k_; ++t) {
      double gamma = 0;
      for (int q = 0; q < 4; ++q) gamma += 1.0 / (l[T_(t, q)] * l[T_(t, q)]);
      gamma = rho_ * gamma + mu_ * beta_[t] / ((ev.vol[t] - eps) * (ev.vol[t] - eps));
      const Eigen::Matrix<double, 12, 1> g = energy::tet_volume_gradient(
          x.segment<3>(3 * T_(t, 0)), x.segment<3>(3 * T_(t, 1)), x.segment<3>(3 * T_(t, 2)), x.segment<3>(3 * T_(t, 3)));
      for (int q = 0; q < 4; ++q)
        add_block(T_(t, q), T_(t, q), -1, gamma * g.segment<3>(3 * q) * g.segment<3>(3 * q).transpose());
      for (int e = 0; e < 6; ++e) {
        const int a = kEdgeVertices[e][0], b = kEdgeVertices[e][1];
        add_block(T_(t, a), T_(t, b), TE(t, e), gamma * g.segment<3>(3 * a) * g.segment<3>(3 * b).transpose());
      }
    }
    // Translations are a null space of every term; gradients never have a translation part.
    const double shift = 1e-10 * Eigen::Map<Eigen::VectorXd>(M_.valuePtr(), M_.nonZeros()).cwiseAbs().maxCoeff();
    for (int i = 0; i < n_; ++i)
      for (int a = 0; a < 3; ++a) M_.valuePtr()[diag_slot_[6 * i + a * (a + 1) / 2 + a]] += shift;
    if (!cholesky_->factorize(M_)) throw std::runtime_error("preconditioner is not positive definite");
  }

  // L-BFGS with the Cholesky factor as initial inverse Hessian; returns iterations used.
  int minimize_inner(Eigen::VectorXd& x, Evaluation& ev, double tol, int budget, Clock::time_point start) {
    std::deque<Eigen::VectorXd> S, Y;
    std::deque<double> RHO;
    constexpr int kMemory = 12;
    int it = 0;
    for (; it < budget; ++it) {
      if (optimality(ev) <= tol) break;
      // Two-loop recursion.
      Eigen::VectorXd q = ev.grad;
      std::vector<double> alpha(S.size());
      for (int m = static_cast<int>(S.size()) - 1; m >= 0; --m) {
        alpha[m] = RHO[m] * S[m].dot(q);
        q -= alpha[m] * Y[m];
      }
      Eigen::VectorXd d = cholesky_->solve(q);
      for (size_t m = 0; m < S.size(); ++m) {
        const double b = RHO[m] * Y[m].dot(d);
        d += (alpha[m] - b) * S[m];
      }
      d = -d;
      remove_translation(d);
      double slope = d.dot(ev.grad);
      if (!(slope < 0)) {  // not a descent direction: restart from the preconditioned gradient
        S.clear(), Y.clear(), RHO.clear();
        d = -cholesky_->solve(ev.grad);
        remove_translation(d);
        slope = d.dot(ev.grad);
      }
      // Backtracking line search that never leaves the region vol > eps.
      double step = 1.0;
      Evaluation trial;
      Eigen::VectorXd x_new;
      bool accepted = false;
      for (int ls = 0; ls < 40; ++ls, step *= 0.5) {
        x_new = x + step * d;
        trial = evaluate(x_new);
        if (trial.feasible && trial.phi <= ev.phi + 1e-4 * step * slope) {
          accepted = true;
          break;
        }
      }
      if (!accepted) break;
      Eigen::VectorXd s = x_new - x, y = trial.grad - ev.grad;
      const double sy = s.dot(y);
      if (sy > 1e-12 * s.norm() * y.norm()) {
        S.push_back(std::move(s));
        Y.push_back(std::move(y));
        RHO.push_back(1.0 / sy);
        if (static_cast<int>(S.size()) > kMemory) S.pop_front(), Y.pop_front(), RHO.pop_front();
      }
      x = std::move(x_new);
      ev = std::move(trial);
      if (o_.on_iteration) {
        IterationInfo info;
        info.iteration = it;
        info.energy = ev.energy;
        info.constraint_violation = ev.c.cwiseAbs().maxCoeff();
        info.optimality = optimality(ev);
        info.seconds = seconds(start);
        if (!o_.on_iteration(info)) return budget;
      }
    }
    return it;
  }

  const energy::UnfoldingProblem& p_;
  const SolveOptions& o_;
  int n_ = 0, k_ = 0;
  Eigen::MatrixXi T_;
  Eigen::VectorXd beta_, lambda_;
  double rho_ = 0, mu_ = 0;
  Eigen::SparseMatrix<double> M_;
  std::vector<int> diag_slot_, edge_slot_;
  std::unique_ptr<SparseCholesky> cholesky_;
};

}  // namespace

namespace detail {
std::pair<double, Eigen::VectorXd> alm_merit(const energy::UnfoldingProblem& problem, const Eigen::VectorXd& x,
                                             const Eigen::VectorXd& lambda, double rho, double mu) {
  SolveOptions options;
  AlmSolver solver(problem, options);
  return solver.merit(x, lambda, rho, mu);
}
}  // namespace detail

SolveResult solve_with_alm(const energy::UnfoldingProblem& problem, const SolveOptions& options) {
  AlmSolver solver(problem, options);
  return solver.run();
}

}  // namespace unfold::solve
