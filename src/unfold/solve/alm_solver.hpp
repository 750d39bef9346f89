#pragma once
// A solver written for the unfolding problem: an augmented Lagrangian on the one-ring volume
// equalities (Eq. 5), a log barrier plus a step cap on the tet inequalities (Eq. 6), and
// L-BFGS on the resulting function preconditioned by a sparse Cholesky factor (CHOLMOD, pattern
// analysed once) of the spring stiffness plus a per-tet Gauss-Newton volume term. The concave
// charge curvature is left to the L-BFGS updates, which is what lets the shape unfold.
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/solve_options.hpp"

namespace unfold::solve {

/// Same problem, start and stopping rule as solve_with_ipopt: converged when the largest
/// relative constraint violation is below options.constraint_tolerance and the scaled
/// first-order optimality below options.optimality_tolerance.
SolveResult solve_with_alm(const energy::UnfoldingProblem& problem, const SolveOptions& options = {});

}  // namespace unfold::solve

namespace unfold::solve::detail {
/// The solver's merit function (value, gradient with translations removed) at multipliers
/// lambda (n), penalty rho and barrier weight mu; for derivative tests.
std::pair<double, Eigen::VectorXd> alm_merit(const energy::UnfoldingProblem& problem, const Eigen::VectorXd& x,
                                             const Eigen::VectorXd& lambda, double rho, double mu);
}  // namespace unfold::solve::detail
