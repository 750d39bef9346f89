#pragma once
// A solver written for the unfolding problem: a primal-dual interior-point Newton method.
//  - Eq. 6 (vol_t >= eps) through a log barrier whose curvature is condensed into the Hessian,
//    so the linear system has one row per dof and one per one-ring equality (4 n rows) instead of
//    the 3 n + n + k of a general-purpose interior-point code;
//  - Eq. 5 (one-ring volumes) through the KKT system [W J^T; J 0], W the exact Lagrangian Hessian
//    (charge -I, spring curvature, the constraints' volume Hessians, the barrier), factorized
//    with MUMPS LDL^T on a pattern analysed once; the inertia shows whether W is positive on
//    the constraints' tangent space, and a diagonal shift fixes it when not;
//  - the rigid motions, which every term ignores, pinned by 6 dofs (a gauge: the charge is
//    evaluated in its translation-free pairwise form), so the KKT matrix has a known inertia;
//  - an l1 merit function with a backtracking line search that never lets a tet's slack shrink
//    below 1 % of its current value (fraction to the boundary).
// Same problem, start and stopping rule as solve_with_ipopt: the scaled first-order optimality
// (objective scaled by n, dual residual divided by Ipopt's multiplier scaling s_d) below
// options.optimality_tolerance and the largest relative volume error below
// options.constraint_tolerance.
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/solve_options.hpp"

namespace unfold::solve {

/// Minimizes Eq. 4 subject to Eqs. 5 and 6 from the rest state; the result's centroid is 0.
SolveResult solve_with_newton(const energy::UnfoldingProblem& problem, const SolveOptions& options = {});

}  // namespace unfold::solve
