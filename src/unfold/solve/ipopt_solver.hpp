#pragma once
// Reference solver: Ipopt's interior-point method (the open counterpart of the paper's KNITRO)
// with exact sparse gradient, constraint Jacobian and Lagrangian Hessian.
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/solve_options.hpp"

namespace unfold::solve {

/// Minimizes Eq. 4 subject to Eq. 5, Eq. 6 and a fixed centroid, from the rest state.
/// Variables: the 3n vertex coordinates, and with the log charge (ChargeForm::log, the default
/// of CanonicalPoseOptions; UnfoldingProblem's own default is linear) one more, t = |x|^2 / n at index 3n (the log's argument as a variable keeps the Hessian sparse).
/// Constraints, in order: 3 centroid rows (sum x_i / n = 0), n one-ring rows (ring_i / l_i = 1),
/// k tet rows (vol_t / vol0_t >= eps / vol0_t), and with the log charge the row t - |x|^2 / n = 0. Ignores SolveOptions::initial_dofs and
/// initial_barrier (Newton only). Throws unfold::Error for a problem with an active region charge
/// or pose guide, whose terms the adapter does not hand Ipopt.
SolveResult solve_with_ipopt(const energy::UnfoldingProblem& problem, const SolveOptions& options = {});

}  // namespace unfold::solve

namespace unfold::solve::detail {

/// What the Ipopt adapter hands Ipopt at a point, as dense matrices (small problems only;
/// for derivative tests) at x (N = 3n, or 3n + 1 with the log charge: solve_with_ipopt's
/// variables): objective, gradient (N), constraints g (m), Jacobian (m x N) and the full symmetric
/// Lagrangian Hessian obj_factor * H_E + sum lambda_c H_c (N x N). Throws unfold::Error when x or
/// lambda has another size.
struct DenseDerivatives {
  double objective = 0;
  Eigen::VectorXd gradient, constraints;
  Eigen::MatrixXd jacobian, hessian;
};
DenseDerivatives ipopt_derivatives_dense(const energy::UnfoldingProblem& problem, const Eigen::VectorXd& x,
                                         double obj_factor, const Eigen::VectorXd& lambda);

}  // namespace unfold::solve::detail
