#include "unfold/solve/newton_solver.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "unfold/common/error.hpp"
#include "unfold/common/timing.hpp"
#include "unfold/energy/tet_volume.hpp"
#include "unfold/solve/symmetric_indefinite_solver.hpp"

namespace unfold::solve {
namespace {

using energy::kTetEdgeVertices;

using Clock = std::chrono::steady_clock;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Quantities of one primal point x.
struct Point {
  Eigen::VectorXd x;    // 3n dofs
  Eigen::VectorXd vol;  // k tet volumes
  Eigen::VectorXd s;    // k slacks vol_t / vol0_t - eps / vol0_t (Ipopt's g - g_L)
  Eigen::VectorXd c;    // n one-ring residuals ring_i / l_i - 1
  Eigen::VectorXd xc;   // x with its centroid moved to 0
  energy::ChargeDerivatives charge;  // phi at I = |xc|^2 / n
  double f = 0;         // n * Eq. 4, charge in its pairwise (translation-free) form
  bool interior = false;
};

// The KKT matrix is stored per vertex as unknowns (dx_i, dy_i) at 4 i .. 4 i + 3; one triangle of
// a vertex's 4x4 diagonal block (10 entries) at 10 i, and for every edge (i < j) the 15 entries of
// the block with the rows of j and the columns of i at 10 n + 15 e: the 3x3 Hessian block, the
// Jacobian row of y_j over x_i, and the Jacobian row of y_i over x_j (stored transposed).
class NewtonSolver {
 public:
  NewtonSolver(const energy::UnfoldingProblem& p, const SolveOptions& o)
      : p_(p), o_(o), n_(p.num_vertices()), k_(p.num_tets()), T_(p.tets()), E_(p.edges()), TE_(p.tet_edges()) {
    vol0_ = p.rest_tet_volumes();
    ring0_ = p.rest_one_ring_volumes();
    lower_ = Eigen::VectorXd(k_);
    for (int t = 0; t < k_; ++t) lower_[t] = p.epsilon() / vol0_[t];
    choose_gauge();
    build_pattern();
  }

  SolveResult run() {
    const auto start = Clock::now();
    SolveResult result;
    result.energy_initial = p_.energy(centered(p_.rest_dofs()));
    const bool warm = o_.initial_dofs.size() > 0;
    if (warm && o_.initial_dofs.size() != p_.num_dofs()) throw Error("the initial state has the wrong size");
    Point pt = evaluate(centered(warm ? o_.initial_dofs : p_.rest_dofs()));
    if (!pt.interior) throw Error(warm ? "the initial state violates Eq. 6" : "the rest state violates Eq. 6");
    Eigen::VectorXd y = Eigen::VectorXd::Zero(n_);
    double mu = o_.initial_barrier;
    Eigen::VectorXd z = mu * pt.s.cwiseInverse();
    Eigen::VectorXd nu = Eigen::VectorXd::Zero(n_);  // per-constraint l1 penalties of the merit function
    double shift_last = 0;  // Hessian shift that gave the right inertia last time
    double convex_shift_last = 0;  // the same for the convexified matrix
    bool convex_next = false;      // start the next step with the convexified matrix
    int factorizations = 0;
    std::string status = "maximum number of iterations exceeded";
    bool converged = false;
    int it = 0;
    for (;; ++it) {
      const Eigen::VectorXd grad_f = objective_gradient(pt);
      const Errors err = errors(pt, grad_f, y, z);
      report(it, pt, err, mu, shift_last, start);
      if (err.total <= o_.optimality_tolerance && err.primal <= o_.constraint_tolerance) {
        converged = true;
        status = "optimal solution found";
        break;
      }
      if (it >= o_.max_iterations) break;
      if (o_.on_iteration) {
        IterationInfo info;
        info.iteration = it;
        info.energy = pt.f / n_;
        info.constraint_violation = err.primal;
        info.optimality = err.total;
        info.seconds = seconds_since(start);
        if (!o_.on_iteration(info)) {
          status = "stopped by request";
          break;
        }
      }
      // Monotone barrier update (Fiacco-McCormick, as Ipopt's default): decrease mu while the
      // current point already solves the barrier problem well enough.
      const double mu_min = std::min(o_.optimality_tolerance, o_.constraint_tolerance) / 10.0;
      while (mu > mu_min && barrier_error(err, pt, z, mu) <= kBarrierTolFactor * mu) {
        mu = std::max(mu_min, std::min(0.2 * mu, std::pow(mu, 1.5)));  // Ipopt's kappa_mu, theta_mu
        nu.setZero();  // the merit function changed
      }
      const double tau = std::max(0.99, 1.0 - mu);

      // Newton step on the barrier problem with inertia correction.
      Eigen::VectorXd dx, dy;
      double shift = 0;
      bool step_ok = false;
      // Fallback matrices for when the exact one has the wrong inertia at the last working shift:
      // the dropped curvature of SolveOptions::convex_first_stage (first barrier stage only), else
      // the projected barrier blocks of SolveOptions::projected_fallback (any stage; the exact
      // matrix gets the first try again after every full step: it alone converges quadratically).
      const bool drop_allowed = o_.convex_first_stage && mu == o_.initial_barrier;
      const bool convex_allowed = drop_allowed || o_.projected_fallback;
      const Curvature fallback = drop_allowed ? Curvature::dropped : Curvature::projected;
      bool convex = convex_allowed && convex_next;
      set_low_rank(pt);  // the charge's dense part depends on the point only, not on the shift
      auto decayed = [](double s) { return s / kShiftDecrease < kMinShift ? 0.0 : s / kShiftDecrease; };
      // The curvature last assembled at this point: a retry at another shift with it only
      // restores the diagonal and adds the new shift (the projected blocks' eigensolves are most
      // of an assembly, and a projected step can take six shifts).
      std::optional<Curvature> assembled_curvature;
      for (int attempt = 0; attempt < 30 && !step_ok; ++attempt) {
        // Start from a third of the last working shift (0 once it has decayed), then grow it.
        if (attempt == 0) {
          shift = decayed(convex ? convex_shift_last : shift_last);
        } else if (!convex && convex_allowed) {
          convex = true;
          shift = decayed(convex_shift_last);
        } else if (shift == 0) {
          shift = kFirstShift;
        } else {
          shift *= (convex ? convex_shift_last : shift_last) == 0 ? 100.0 : 8.0;
        }
        auto t_a = Clock::now();
        const Curvature curvature = convex ? fallback : Curvature::exact;
        if (assembled_curvature != curvature) {
          assemble(pt, y, z, curvature);
          assembled_curvature = curvature;
        }
        set_shift(shift);
        auto t_f = Clock::now();
        const bool factorized = kkt_->factorize(values_);
        ++factorizations;
        const int negative = factorized ? negative_eigenvalues() : -1;
        if (o_.verbosity >= 2)
          std::fprintf(stderr, "  assemble %.3fs factorize %.3fs shift %.2e negative %d (want %d)\n",
                       std::chrono::duration<double>(t_f - t_a).count(), seconds_since(t_f), shift, negative, n_);
        step_ok = negative == n_;
      }
      if (!step_ok) {
        status = "could not make the Newton matrix positive on the constraints' tangent space";
        break;
      }
      (convex ? convex_shift_last : shift_last) = shift;
      if (o_.verbosity >= 2)
        std::fprintf(stderr, "  step with the %s matrix, shift %.2e\n",
                     !convex ? "exact" : fallback == Curvature::dropped ? "convexified" : "projected", shift);
      Eigen::VectorXd rhs(4 * n_);
      {
        const Eigen::VectorXd r = dual_residual(pt, grad_f, y, mu * pt.s.cwiseInverse());
        for (int i = 0; i < n_; ++i) {
          for (int c = 0; c < 3; ++c) rhs[4 * i + c] = pinned_[3 * i + c] ? 0.0 : -r[3 * i + c];
          rhs[4 * i + 3] = -pt.c[i];
        }
      }
      const Eigen::VectorXd u = solve_kkt(rhs);
      if (o_.verbosity >= 2) std::fprintf(stderr, "  kkt relative residual %.2e\n", (kkt_times(u) - rhs).norm() / rhs.norm());
      dx.resize(3 * n_);
      dy.resize(n_);
      for (int i = 0; i < n_; ++i) {
        dx.segment<3>(3 * i) = u.segment<3>(4 * i);
        dy[i] = u[4 * i + 3];
      }
      // Bound multiplier step from the linearized complementarity S z = mu.
      const Eigen::VectorXd ds = slack_directional_derivative(pt, dx);
      const Eigen::VectorXd dz = (mu * pt.s.cwiseInverse() - z).array() - z.array() * ds.array() / pt.s.array();
      double alpha_z = 1.0;
      for (int t = 0; t < k_; ++t)
        if (dz[t] < 0) alpha_z = std::min(alpha_z, -tau * z[t] / dz[t]);

      // Line search on phi = f - mu sum log s + nu |c|_1.
      // Weighted l1 merit: each constraint's weight just above its multiplier (a single weight
      // above the largest multiplier over-penalizes the many small one-rings and stalls steps).
      nu = nu.cwiseMax(1.1 * (y + dy).cwiseAbs());
      const double phi0 = merit(pt, mu, nu);
      const Eigen::VectorXd barrier_grad = dual_residual(pt, grad_f, Eigen::VectorXd::Zero(n_), mu * pt.s.cwiseInverse());
      const double slope = barrier_grad.dot(dx) - nu.dot(pt.c.cwiseAbs());
      // First trial step: the fraction to the boundary of the linearized slacks (exact for the
      // bound multipliers, a good guess for the cubic tet volumes); halving after that.
      double alpha = 1.0;
      for (int t = 0; t < k_; ++t)
        if (ds[t] < 0) alpha = std::min(alpha, -tau * pt.s[t] / ds[t]);
      Point trial;
      bool accepted = false;
      int boundary_rejects = 0;
      auto inside = [&](const Point& q) {
        return q.interior && !(q.s.array() < (1.0 - tau) * pt.s.array()).any();
      };
      int corrections = 0;
      for (int ls = 0; ls < 40; ++ls, alpha *= 0.5) {
        trial = evaluate(pt.x + alpha * dx);
        if (!inside(trial)) {
          ++boundary_rejects;
          continue;
        }
        if (merit(trial, mu, nu) <= phi0 + 1e-4 * alpha * std::min(slope, 0.0)) {
          accepted = true;
          break;
        }
        // Second-order correction of a rejected full step (the Maratos effect: the constraints'
        // curvature makes a superlinearly convergent step look worse under the l1 merit). It
        // reuses the factorization: min-norm move back onto the linearized constraints.
        if (ls == 0) {
          Eigen::VectorXd x_soc = pt.x + dx;
          for (; corrections < kMaxCorrections; ++corrections) {
            Eigen::VectorXd rhs_soc = Eigen::VectorXd::Zero(4 * n_);
            for (int i = 0; i < n_; ++i) rhs_soc[4 * i + 3] = -trial.c[i];
            const Eigen::VectorXd u_soc = solve_kkt(rhs_soc);
            for (int i = 0; i < n_; ++i) x_soc.segment<3>(3 * i) += u_soc.segment<3>(4 * i);
            Point corrected = evaluate(x_soc);
            if (!inside(corrected)) break;
            const bool better = corrected.c.cwiseAbs().sum() < trial.c.cwiseAbs().sum();
            trial = std::move(corrected);
            if (merit(trial, mu, nu) <= phi0 + 1e-4 * std::min(slope, 0.0)) {
              accepted = true;
              break;
            }
            if (!better) break;
          }
          if (accepted) {
            ++corrections;
            break;
          }
        }
      }
      if (o_.verbosity >= 2) std::fprintf(stderr, "  alpha %.3g alpha_z %.3g nu %.3g boundary rejects %d slope %.3g corrections %d\n", alpha, alpha_z, nu.maxCoeff(), boundary_rejects, slope, corrections);
      if (!accepted) {
        status = "line search failed";
        break;
      }
      pt = std::move(trial);
      // A step cut below kShortStep means the quadratic model was poor well before the full step:
      // a nearly flat direction (a limb swinging at a joint, a coil unwinding) made the step huge.
      // Raise the next iteration's shift, as Levenberg-Marquardt does, so the step shrinks toward
      // the gradient in those directions; the usual decay brings it back once full steps pass.
      // (Ipopt keeps the shift at the smallest that gives the right inertia; on McGill snakes and
      // spectacles that meant hundreds of steps of alpha = 2^-9.)
      if (alpha < kShortStep) {
        double& s = convex ? convex_shift_last : shift_last;
        s = std::max(10.0 * s, charge_curvature(pt));
      }
      // After a convexified step that was cut, start the next one convexified as well (trying the
      // exact matrix first cost a second factorization per step); a full step means the model
      // was good, so the exact matrix gets its chance again.
      convex_next = convex && alpha < 1.0;
      y += alpha * dy;
      z += alpha_z * dz;
      // Keep the bound multipliers within a factor 1e10 of their primal-dual estimate (Ipopt).
      for (int t = 0; t < k_; ++t) z[t] = std::clamp(z[t], mu / (1e10 * pt.s[t]), 1e10 * mu / pt.s[t]);
    }
    result.x = centered(pt.x);
    result.converged = converged;
    result.status = status;
    result.iterations = it;
    result.factorizations = factorizations;
    result.energy_final = p_.energy(result.x);
    result.seconds = seconds_since(start);
    return result;
  }

 private:
  static constexpr double kBarrierTolFactor = 10.0;  // Ipopt's barrier_tol_factor
  static constexpr double kFirstShift = 1e-4, kMinShift = 1e-8;
  static constexpr double kMultiplierRegularization = 1e-8;
  static constexpr int kMaxCorrections = 4;  // Ipopt's max_soc
  static constexpr double kShiftDecrease = 3.0;  // Ipopt's kappa_w^-
  static constexpr double kShortStep = 0.1;
  static constexpr int kTetChunk = 4096;  // tets whose blocks are computed in parallel, then added

  // What the Newton matrix holds of the curvature that can make it indefinite.
  enum class Curvature {
    exact,      // the Lagrangian's Hessian
    projected,  // each tet's block m Hess(vol) + sigma g g^T projected onto the PSD matrices
                // where the bound multiplier dominates m (SolveOptions::projected_fallback)
    dropped,    // compressive spring curvature and tet-volume Hessians dropped (convex_first_stage)
  };

  // The charge's (negative) curvature per dof in these units (f = n E), -2 phi'(I): a shift of
  // this size cancels it.
  static double charge_curvature(const Point& pt) { return -2.0 * pt.charge.d1; }

  struct Errors {
    double dual = 0, primal = 0, complementarity = 0, total = 0;
    double complementarity_scale = 1;  // Ipopt's s_c
  };

  // Translations and rotations change nothing: fix vertex a completely, two coordinates of b and
  // one of c (spread-out vertices, the coordinates that pin the rotation best).
  void choose_gauge() {
    const Eigen::VectorXd& x = p_.rest_dofs();
    auto pos = [&](int i) -> Eigen::Vector3d { return x.segment<3>(3 * i); };
    int a = 0, b = 0, c = 0;
    for (int i = 0; i < n_; ++i)
      if (pos(i).squaredNorm() > pos(a).squaredNorm()) a = i;
    for (int i = 0; i < n_; ++i)
      if ((pos(i) - pos(a)).squaredNorm() > (pos(b) - pos(a)).squaredNorm()) b = i;
    const Eigen::Vector3d ab = (pos(b) - pos(a)).normalized();
    auto off_line = [&](int i) { return (pos(i) - pos(a) - (pos(i) - pos(a)).dot(ab) * ab).squaredNorm(); };
    for (int i = 0; i < n_; ++i)
      if (off_line(i) > off_line(c)) c = i;
    pinned_.assign(3 * n_, 0);
    int along;
    ab.cwiseAbs().maxCoeff(&along);
    int normal_axis;
    ab.cross(pos(c) - pos(a)).cwiseAbs().maxCoeff(&normal_axis);
    for (int d = 0; d < 3; ++d) {
      pinned_[3 * a + d] = 1;
      if (d != along) pinned_[3 * b + d] = 1;
    }
    pinned_[3 * c + normal_axis] = 1;
  }

  Eigen::VectorXd centered(const Eigen::VectorXd& x) const {
    Eigen::VectorXd out = x;
    Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>> m(out.data(), 3, n_);
    m.colwise() -= m.rowwise().mean();
    return out;
  }

  Point evaluate(const Eigen::VectorXd& x) const {
    Point pt;
    pt.x = x;
    pt.vol = p_.tet_volumes_of(x);
    pt.s = pt.vol.cwiseQuotient(vol0_) - lower_;
    pt.interior = (pt.s.array() > 0).all();
    pt.c = energy::sum_over_one_rings(T_, pt.vol, n_).cwiseQuotient(ring0_).array() - 1.0;
    pt.xc = centered(x);
    pt.charge = p_.charge_derivatives(pt.xc.squaredNorm() / n_);
    pt.f = n_ * (pt.charge.value + p_.spring_energy(x) + p_.region_charge().energy(x) + p_.pose_guide().energy(x));
    return pt;
  }

  double merit(const Point& pt, double mu, const Eigen::VectorXd& nu) const {
    return pt.f - mu * pt.s.array().log().sum() + nu.dot(pt.c.cwiseAbs());
  }

  // Gradient of f (= n * Eq. 4 with the pairwise charge).
  Eigen::VectorXd objective_gradient(const Point& pt) const {
    // The springs do not see translations, so the centered state gives both their gradient and
    // the pairwise charge's, 2 phi'(I) (x_i - mean).
    Eigen::VectorXd g = Eigen::VectorXd::Zero(3 * n_);
    p_.add_energy_gradient(pt.xc, n_, g);
    return g;
  }

  // grad f + J^T y - G^T w (w: bound multipliers or mu / s), pinned dofs zeroed.
  Eigen::VectorXd dual_residual(const Point& pt, const Eigen::VectorXd& grad_f, const Eigen::VectorXd& y,
                                const Eigen::VectorXd& w) const {
    Eigen::VectorXd r = grad_f;
    const Eigen::VectorXd y_over_l = y.cwiseQuotient(ring0_);
    for (int t = 0; t < k_; ++t) {
      double a = -w[t] / vol0_[t];
      for (int q = 0; q < 4; ++q) a += y_over_l[T_(t, q)];
      const Vec12 g = volume_gradient(pt.x, t);
      for (int q = 0; q < 4; ++q) r.segment<3>(3 * T_(t, q)) += a * g.segment<3>(3 * q);
    }
    for (int d = 0; d < 3 * n_; ++d)
      if (pinned_[d]) r[d] = 0;
    return r;
  }

  // Scaled errors of Ipopt's stopping test (the complementarity against mu = 0).
  Errors errors(const Point& pt, const Eigen::VectorXd& grad_f, const Eigen::VectorXd& y,
                const Eigen::VectorXd& z) const {
    constexpr double s_max = 100.0;
    const double m = n_ + k_;
    const double s_d = std::max(s_max, (y.cwiseAbs().sum() + z.cwiseAbs().sum()) / m) / s_max;
    Errors e;
    e.complementarity_scale = std::max(s_max, z.cwiseAbs().sum() / k_) / s_max;
    e.dual = dual_residual(pt, grad_f, y, z).cwiseAbs().maxCoeff() / s_d;
    e.primal = pt.c.cwiseAbs().maxCoeff();
    e.complementarity = pt.s.cwiseProduct(z).cwiseAbs().maxCoeff() / e.complementarity_scale;
    e.total = std::max({e.dual, e.primal, e.complementarity});
    return e;
  }

  // The same error for the barrier problem at mu: only the complementarity term changes.
  static double barrier_error(const Errors& e, const Point& pt, const Eigen::VectorXd& z, double mu) {
    const double complementarity = (pt.s.cwiseProduct(z).array() - mu).abs().maxCoeff() / e.complementarity_scale;
    return std::max({e.dual, e.primal, complementarity});
  }

  Vec12 volume_gradient(const Eigen::VectorXd& x, int t) const {
    return energy::tet_volume_gradient(x.segment<3>(3 * T_(t, 0)), x.segment<3>(3 * T_(t, 1)),
                                       x.segment<3>(3 * T_(t, 2)), x.segment<3>(3 * T_(t, 3)));
  }

  // Linearized change of every slack along dx.
  Eigen::VectorXd slack_directional_derivative(const Point& pt, const Eigen::VectorXd& dx) const {
    Eigen::VectorXd ds(k_);
    for (int t = 0; t < k_; ++t) {
      const Vec12 g = volume_gradient(pt.x, t);
      double v = 0;
      for (int q = 0; q < 4; ++q) v += g.segment<3>(3 * q).dot(dx.segment<3>(3 * T_(t, q)));
      ds[t] = v / vol0_[t];
    }
    return ds;
  }

  void build_pattern() {
    const int e_count = static_cast<int>(E_.rows());
    const int nnz = 10 * n_ + 15 * e_count;
    std::vector<int> rows(nnz), cols(nnz);
    for (int i = 0; i < n_; ++i)
      for (int a = 0, s = 10 * i; a < 4; ++a)
        for (int b = 0; b <= a; ++b, ++s) rows[s] = 4 * i + a, cols[s] = 4 * i + b;
    for (int e = 0; e < e_count; ++e) {
      const int i = E_(e, 0), j = E_(e, 1);
      int s = 10 * n_ + 15 * e;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b, ++s) rows[s] = 4 * j + a, cols[s] = 4 * i + b;
      for (int c = 0; c < 3; ++c, ++s) rows[s] = 4 * j + 3, cols[s] = 4 * i + c;
      for (int c = 0; c < 3; ++c, ++s) rows[s] = 4 * j + c, cols[s] = 4 * i + 3;
    }
    // Entries in a pinned dof's row or column are zeroed after assembly (its diagonal set to 1).
    for (int s = 0; s < nnz; ++s) {
      const bool pin_r = rows[s] % 4 != 3 && pinned_[3 * (rows[s] / 4) + rows[s] % 4];
      const bool pin_c = cols[s] % 4 != 3 && pinned_[3 * (cols[s] / 4) + cols[s] % 4];
      if (rows[s] == cols[s] && pin_r) pinned_diagonal_slots_.push_back(s);
      else if (pin_r || pin_c) pinned_offdiagonal_slots_.push_back(s);
    }
    values_.assign(nnz, 0.0);
    unshifted_diagonal_.assign(3 * static_cast<size_t>(n_), 0.0);
    rows_ = rows;
    cols_ = cols;
    kkt_ = std::make_unique<SymmetricIndefiniteSolver>(4 * n_, rows, cols, 4);  // a vertex's dx, dy, dz, y
    if (o_.verbosity >= 2) std::fprintf(stderr, "  Newton matrix %d x %d, ordering %s\n", 4 * n_, 4 * n_, kkt_->analysis().c_str());
  }

  static int diag_slot(int i, int a, int b) { return 10 * i + a * (a + 1) / 2 + b; }  // a >= b
  int edge_slot(int e) const { return 10 * n_ + 15 * e; }

  void add_vertex_block(int i, const Eigen::Matrix3d& K) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b <= a; ++b) values_[diag_slot(i, a, b)] += K(a, b);
  }
  // Adds the block K = d2/(dx_i dx_j) (i != j) to the stored block of their edge.
  void add_pair_block(int i, int j, int e, const Eigen::Matrix3d& K) {
    const bool i_is_row = i > j;  // the stored block has the rows of the larger index
    double* v = values_.data() + edge_slot(e);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) v[3 * a + b] += i_is_row ? K(a, b) : K(b, a);
  }

  // W in the dof rows, J in the multiplier rows, pinned dofs decoupled.
  void assemble(const Point& pt, const Eigen::VectorXd& y, const Eigen::VectorXd& z, Curvature curvature) {
    const bool convex = curvature == Curvature::dropped;
    std::fill(values_.begin(), values_.end(), 0.0);
    const double charge_diagonal = -charge_curvature(pt);  // charge: 2 phi'(I) I
    for (int i = 0; i < n_; ++i)
      for (int a = 0; a < 3; ++a)
        values_[diag_slot(i, a, a)] += charge_diagonal + region_diagonal_[i] + n_ * p_.pose_guide().hessian_diagonal(i);
    for (int e = 0; e < E_.rows(); ++e) {
      const int i = E_(e, 0), j = E_(e, 1);
      // Exact spring curvature, compressive (negative) part included: dropping it (projected
      // Newton) made the final convergence linear, 150 iterations instead of 24 on McGill b60.
      const Eigen::Matrix3d K = p_.spring_hessian_block(e, pt.x, n_, !convex);
      add_vertex_block(i, K);
      add_vertex_block(j, K);
      add_pair_block(i, j, e, -K);
    }
    const Eigen::VectorXd y_over_l = y.cwiseQuotient(ring0_);
    // Each tet's volume gradient g and 12 x 12 block m Hess(vol) + sigma g g^T (m the Lagrangian
    // weight of its volume Hessian, sigma g g^T the condensed barrier), computed in parallel a
    // chunk at a time (the projection's eigensolves are most of the assembly), then added
    // serially with the one-ring Jacobian rows g gives.
    struct TetTerms {
      Vec12 g;
      Mat12 B;
    };
    auto tet_terms = [&](int t, TetTerms& out) {
      const Eigen::Vector3d X[4] = {pt.x.segment<3>(3 * T_(t, 0)), pt.x.segment<3>(3 * T_(t, 1)),
                                    pt.x.segment<3>(3 * T_(t, 2)), pt.x.segment<3>(3 * T_(t, 3))};
      const Vec12& g = out.g = energy::tet_volume_gradient(X[0], X[1], X[2], X[3]);
      Mat12& B = out.B;
      double m = -z[t] / vol0_[t];
      for (int q = 0; q < 4; ++q) m += y_over_l[T_(t, q)];
      const double sigma = z[t] / (pt.s[t] * vol0_[t] * vol0_[t]);
      B = sigma * g * g.transpose();
      if (convex) return;  // the volume Hessian is indefinite whatever its weight
      B += m * energy::tet_volume_hessian(X[0], X[1], X[2], X[3]);
      // A bound multiplier z_t far above the one-ring ones (a tet near eps, a sliver at rest)
      // makes m very negative and the block's negative curvature huge: the exact matrix then
      // needs shifts of up to 1e6 (SCAPE mesh000 at TetGen -pY), which turn the first dozen
      // steps into gradient steps. Clamping the block's negative eigenvalues removes only that.
      if (curvature == Curvature::projected && m < 0) {
        const Eigen::SelfAdjointEigenSolver<Mat12> es(B);
        B = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
      }
    };
    std::vector<TetTerms> chunk(static_cast<size_t>(std::min(k_, kTetChunk)));
    for (int t0 = 0; t0 < k_; t0 += kTetChunk) {
      const int t1 = std::min(k_, t0 + kTetChunk);
      tbb::parallel_for(t0, t1, [&](int t) { tet_terms(t, chunk[t - t0]); });
      for (int t = t0; t < t1; ++t) {
        const Vec12& g = chunk[t - t0].g;
        const Mat12& B = chunk[t - t0].B;
        for (int q = 0; q < 4; ++q) {
          add_vertex_block(T_(t, q), B.block<3, 3>(3 * q, 3 * q));
          // Jacobian of the one-ring rows: row R gets g_p / l_R for every vertex p of the tet.
          const double inv_l = 1.0 / ring0_[T_(t, q)];
          for (int c = 0; c < 3; ++c) values_[10 * T_(t, q) + 6 + c] += g[3 * q + c] * inv_l;
        }
        for (int le = 0; le < 6; ++le) {
          const int a = kTetEdgeVertices[le][0], b = kTetEdgeVertices[le][1];
          add_pair_block(T_(t, a), T_(t, b), TE_(t, le), B.block<3, 3>(3 * a, 3 * b));
          const bool a_small = T_(t, a) < T_(t, b);
          const int small = a_small ? a : b, large = a_small ? b : a;
          double* v = values_.data() + edge_slot(TE_(t, le));
          // Row y_large over x_small, then row y_small over x_large.
          for (int c = 0; c < 3; ++c) v[9 + c] += g[3 * small + c] / ring0_[T_(t, large)];
          for (int c = 0; c < 3; ++c) v[12 + c] += g[3 * large + c] / ring0_[T_(t, small)];
        }
      }
    }
    // Quasi-definite: a tiny negative diagonal on the multiplier rows (static pivoting needs it).
    for (int i = 0; i < n_; ++i) values_[10 * i + 9] = -kMultiplierRegularization;
    for (int s : pinned_offdiagonal_slots_) values_[s] = 0.0;
    for (int s : pinned_diagonal_slots_) values_[s] = 1.0;
    for (int i = 0; i < n_; ++i)
      for (int a = 0; a < 3; ++a) unshifted_diagonal_[3 * i + a] = values_[diag_slot(i, a, a)];
  }

  // W + shift I from the last assembled W: the shift on every free dof's diagonal (pinned dofs
  // keep their 1), from the diagonal assemble() saved, so any number of shifts can follow.
  void set_shift(double shift) {
    for (int i = 0; i < n_; ++i)
      for (int a = 0; a < 3; ++a)
        values_[diag_slot(i, a, a)] = unshifted_diagonal_[3 * i + a] + (pinned_[3 * i + a] ? 0.0 : shift);
  }

  // The pairwise charge's Hessian (f units) is 2 phi' (I - 1 1^T / n) per coordinate plus
  // (4 phi'' / n) xc xc^T; the factorized matrix K has only the sparse 2 phi' I, so the exact
  // matrix is K + U U^T with U the 3 columns sqrt(-2 phi' / n) on the free dofs of each coordinate
  // and, for the log charge (phi'' > 0), the column sqrt(4 phi'' / n) xc. Solves use
  // Sherman-Morrison-Woodbury, the inertia Haynsworth's formula:
  // neg(K + U U^T) = neg(K) + neg(-(I + U^T K^-1 U)) - rank(U).
  // The region charge (if any) adds its diagonal to K (region_diagonal_) and its 4 K columns to U.
  void set_low_rank(const Point& pt) {
    Eigen::MatrixXd region_U;
    p_.region_charge().hessian_parts(pt.x, n_, region_diagonal_, region_U);
    const int global_rank = pt.charge.d2 > 0 ? 4 : 3;
    const int rank = global_rank + static_cast<int>(region_U.cols());
    low_rank_U_ = Eigen::MatrixXd::Zero(4 * n_, rank);
    for (int i = 0; i < n_; ++i)
      for (int c = 0; c < 3; ++c)
        if (!pinned_[3 * i + c]) low_rank_U_.row(4 * i + c).tail(region_U.cols()) = region_U.row(3 * i + c);
    const double per_coordinate = std::sqrt(charge_curvature(pt) / n_);
    const double along_x = global_rank == 4 ? std::sqrt(4.0 * pt.charge.d2 / n_) : 0.0;
    for (int i = 0; i < n_; ++i)
      for (int c = 0; c < 3; ++c)
        if (!pinned_[3 * i + c]) {
          low_rank_U_(4 * i + c, c) = per_coordinate;
          if (global_rank == 4) low_rank_U_(4 * i + c, 3) = along_x * pt.xc[3 * i + c];
        }
  }
  void prepare_low_rank() {
    const Eigen::Index rank = low_rank_U_.cols();
    low_rank_Z_ = kkt_->solve_columns(low_rank_U_);
    low_rank_S_ = Eigen::MatrixXd::Identity(rank, rank) + low_rank_U_.transpose() * low_rank_Z_;
  }
  // Also prepares the low-rank correction used by solve_kkt for this factorization. The correction
  // lowers the factor's count by at most its rank, so when that count is below n or above n + rank
  // the inertia is wrong whatever the correction gives: then the factor's count (or that count
  // less the rank, a lower bound) is returned without the rank-many back-solves.
  int negative_eigenvalues() {
    const int factor_negative = kkt_->negative_eigenvalues();
    const int rank = static_cast<int>(low_rank_U_.cols());
    if (factor_negative < n_) return factor_negative;
    if (factor_negative > n_ + rank) return factor_negative - rank;
    prepare_low_rank();
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(low_rank_S_).eigenvalues();
    return factor_negative + static_cast<int>((ev.array() > 0).count()) - rank;
  }
  Eigen::VectorXd kkt_times(const Eigen::VectorXd& u) const {
    Eigen::VectorXd out = low_rank_U_ * (low_rank_U_.transpose() * u);
    for (size_t s = 0; s < values_.size(); ++s) {
      out[rows_[s]] += values_[s] * u[cols_[s]];
      if (rows_[s] != cols_[s]) out[cols_[s]] += values_[s] * u[rows_[s]];
    }
    return out;
  }
  Eigen::VectorXd solve_kkt(const Eigen::VectorXd& rhs) const {
    Eigen::VectorXd u = kkt_->solve(rhs);
    u -= low_rank_Z_ * low_rank_S_.ldlt().solve(low_rank_U_.transpose() * u);
    return u;
  }

  void report(int it, const Point& pt, const Errors& err, double mu, double shift, Clock::time_point start) const {
    if (o_.verbosity < 1) return;
    std::fprintf(stderr, "newton %3d  E %.10g  primal %.2e  dual %.2e  compl %.2e  mu %.1e  shift %.1e  %.2fs\n", it,
                 pt.f / n_, err.primal, err.dual, err.complementarity, mu, shift, seconds_since(start));
  }

  const energy::UnfoldingProblem& p_;
  const SolveOptions& o_;
  int n_, k_;
  const Eigen::MatrixXi &T_, &E_, &TE_;
  Eigen::VectorXd vol0_, ring0_, lower_;
  std::vector<char> pinned_;
  std::vector<int> pinned_diagonal_slots_, pinned_offdiagonal_slots_;
  std::vector<double> values_;
  std::vector<double> unshifted_diagonal_;  // the dofs' diagonal of the last assembled W, 3n
  std::vector<int> rows_, cols_;
  std::unique_ptr<SymmetricIndefiniteSolver> kkt_;
  Eigen::MatrixXd low_rank_U_, low_rank_Z_, low_rank_S_;
  Eigen::VectorXd region_diagonal_;
};

}  // namespace

SolveResult solve_with_newton(const energy::UnfoldingProblem& problem, const SolveOptions& options) {
  NewtonSolver solver(problem, options);
  return solver.run();
}

}  // namespace unfold::solve
