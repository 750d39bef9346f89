#pragma once
// A solver written for the unfolding problem: a primal-dual interior-point Newton method.
//  - Eq. 6 (vol_t >= eps) through a log barrier whose curvature is condensed into the Hessian,
//    so the linear system has one row per dof and one per one-ring equality (4 n rows) instead of
//    the 3 n + n + 3 + k of a general-purpose interior-point code (Ipopt: 94K rows for SCAPE);
//  - Eq. 5 (one-ring volumes) through the KKT system [W J^T; J -d I], W the exact Lagrangian
//    Hessian (charge, spring curvature with its compressive part, the constraints' volume
//    Hessians, the barrier), factorized by MUMPS LDL^T with static pivoting on a pattern analysed
//    once. The inertia (n negative eigenvalues) certifies that W is positive on the constraints'
//    tangent space; when it is not, the matrix with every near-bound tet's barrier block
//    projected to positive semidefinite is tried (SolveOptions::projected_fallback), and a
//    diagonal shift is raised until the inertia is right, decaying by a third per iteration
//    afterwards (Ipopt's rule without its first unshifted trial);
//  - the rigid motions, which every term ignores, fixed by pinning 6 dofs: the charge is then
//    taken in its translation-free pairwise form, whose Hessian -(I - 1 1^T / n) is the sparse -I
//    plus a rank-3 term handled by Sherman-Morrison-Woodbury (solves) and Haynsworth's inertia
//    formula, so the inertia test is exact;
//  - a weighted l1 merit function (one weight per constraint, just above its multiplier), a
//    first trial step at the linearized fraction to the boundary, backtracking that never lets a
//    tet's slack drop below 1 % of its current value, and second-order corrections against the
//    Maratos effect (one back-solve each);
//  - Ipopt's monotone barrier update (mu_init 0.1, kappa 0.2, theta 1.5; SolveOptions::initial_barrier);
//  - optionally (SolveOptions::convex_first_stage) a convexified matrix instead of large shifts in
//    the first barrier stage.
// Same problem and stopping rule as solve_with_ipopt, and by default the same start (the rest
// state), but unlike Ipopt it honours SolveOptions::initial_dofs and initial_barrier (and takes a
// region charge or pose guide, which Ipopt refuses). The stopping rule: the scaled first-order
// optimality (objective scaled by n, dual residual divided by Ipopt's multiplier scaling s_d,
// complementarity by s_c) below options.optimality_tolerance and the largest relative volume
// error below options.constraint_tolerance.
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/solve_options.hpp"

namespace unfold::solve {

/// Minimizes Eq. 4 (plus the problem's region charge and pose guide, when set) subject to Eqs. 5
/// and 6 from options.initial_dofs (the rest state when empty) with first barrier
/// options.initial_barrier; the result's centroid is 0. energy_initial is the rest state's.
SolveResult solve_with_newton(const energy::UnfoldingProblem& problem, const SolveOptions& options = {});

}  // namespace unfold::solve
