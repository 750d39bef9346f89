#pragma once
// Reference solver: Ipopt's interior-point method (the open counterpart of the paper's KNITRO)
// with exact sparse gradient, constraint Jacobian and Lagrangian Hessian.
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/solve_options.hpp"

namespace unfold::solve {

/// Minimizes Eq. 4 subject to Eq. 5, Eq. 6 and a fixed centroid, from the rest state.
/// Constraints, in order: 3 centroid rows (sum x_i / n = 0), n one-ring rows (ring_i / l_i = 1),
/// k tet rows (vol_t / vol0_t >= eps / vol0_t). Ignores SolveOptions::initial_dofs and
/// initial_barrier (Newton only). Throws unfold::Error for a problem with an active region charge
/// or pose guide, whose terms the adapter does not hand Ipopt.
SolveResult solve_with_ipopt(const energy::UnfoldingProblem& problem, const SolveOptions& options = {});

}  // namespace unfold::solve

namespace unfold::solve::detail {

/// What the Ipopt adapter hands Ipopt at a point, as dense matrices (small problems only;
/// for derivative tests): objective, gradient, constraints g (m), Jacobian (m x 3n) and
/// the full symmetric Lagrangian Hessian obj_factor * H_E + sum lambda_c H_c (3n x 3n).
struct DenseDerivatives {
  double objective = 0;
  Eigen::VectorXd gradient, constraints;
  Eigen::MatrixXd jacobian, hessian;
};
DenseDerivatives ipopt_derivatives_dense(const energy::UnfoldingProblem& problem, const Eigen::VectorXd& x,
                                         double obj_factor, const Eigen::VectorXd& lambda);

}  // namespace unfold::solve::detail
