#pragma once
// Options and result shared by every solver of the unfolding problem, so results compare.
#include <Eigen/Core>
#include <functional>
#include <string>

namespace unfold::solve {

/// What a solver reports after each iteration (SolveOptions::on_iteration).
struct IterationInfo {
  int iteration = 0;               ///< 0 = the start
  double energy = 0;               ///< normalized Eq. 4
  double constraint_violation = 0; ///< max relative constraint violation
  double optimality = 0;           ///< dual infeasibility (solver's measure)
  double seconds = 0;              ///< since the solve started
};

/// Stopping rule and switches of a solve; both solvers read the same fields, so results compare.
struct SolveOptions {
  int max_iterations = 1000;  ///< iteration limit; reaching it is reported as not converged
  /// First-order optimality tolerance (the interior-point method's scaled NLP error).
  double optimality_tolerance = 1e-6;
  /// Largest allowed relative constraint violation (|ring_i / l_i - 1|, tets below eps).
  double constraint_tolerance = 1e-6;
  /// 0 = silent, 1 = one line per iteration on stderr, 2 = the solver's own log.
  int verbosity = 0;
  /// Start (normalized dofs, 3n, every tet above eps) instead of the rest state; empty = rest.
  /// The reported initial energy stays the rest state's. Newton solver only.
  Eigen::VectorXd initial_dofs;
  /// Barrier parameter of the first iteration (Ipopt's mu_init). A start near the solution (a
  /// coarse level's canonical pose) wants a small one: a large one first pushes every tet away
  /// from eps and the solver then spends a barrier stage per decade coming back. Newton only.
  double initial_barrier = 0.1;
  /// Newton only: while the barrier is at initial_barrier, when the exact Newton matrix has the
  /// wrong inertia at the last working shift, factorize a convexified one (compressive spring
  /// curvature and the tet-volume Hessians dropped, so only the charge is concave) instead of
  /// raising the shift. The exact matrix near the rest state needs shifts of up to 1e6 (the
  /// barrier's own concavity on thin tets), which turn the first dozen steps into tiny gradient
  /// steps. After a convexified step the line search cut, the next step starts convexified; after
  /// a full one, with the exact matrix. Off by default: it changes the iterates, hence the poses
  /// of stored databases.
  bool convex_first_stage = false;
  /// Newton only: when the exact Newton matrix has the wrong inertia at the last working shift,
  /// factorize one in which every tet whose bound multiplier outweighs its one-ring multipliers
  /// has its block (barrier and volume Hessian, 12 x 12) projected onto the positive
  /// semidefinite matrices, and raise the shift on that one only if it still needs it. Every
  /// other term stays exact, the charge's concavity included (what unfolds the shape), and the
  /// exact matrix gets the first try again after every full step (after a cut projected step the
  /// projected one does), so the final steps stay quadratic. Near the
  /// rest state the exact matrix needs shifts of up to 1e6 because of slivers (SCAPE mesh000 at
  /// TetGen -pY); with the projected one the first step's shift is 1. convex_first_stage takes
  /// precedence in the first barrier stage.
  bool projected_fallback = true;
  /// Called after every iteration; return false to stop.
  std::function<bool(const IterationInfo&)> on_iteration;
};

/// The outcome of a solve: its last iterate whether or not it converged.
struct SolveResult {
  Eigen::VectorXd x;  ///< normalized dofs of the final state, 3n (x[3i + c]), centroid at 0
  bool converged = false;  ///< both tolerances met (else x is the last iterate)
  std::string status;  ///< solver's termination message
  int iterations = 0;  ///< iterations taken
  int factorizations = 0;  ///< numeric factorizations of the Newton matrix (0 if the solver does not say)
  double energy_initial = 0, energy_final = 0;  ///< normalized Eq. 4 at the rest state and at x (dimensionless)
  double seconds = 0;  ///< wall time of the solve
};

}  // namespace unfold::solve
