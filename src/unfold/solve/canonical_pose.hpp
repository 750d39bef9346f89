#pragma once
// The whole canonical-pose pipeline of Sec. 3 on a triangle surface: tetrahedralize, build the
// unfolding problem, solve, and return the unfolded surface with its diagnostics.
#include <Eigen/Core>
#include <string>

#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/solve_options.hpp"
#include "unfold/tet/tetrahedralize.hpp"

namespace unfold::solve {

/// TetGen radius-edge bound of the canonical pose's tet mesh by default. With quality 0 (TetGen
/// -pY, the paper's tet counts) the tets of a fine surface span whole limbs, and the same alpha
/// stretched the example shape 7.4 % at 2.4K tets and 16.8 % at 31K; with 2 it stretches 11.5 % at
/// 3.0K and 9.9 % at 31K (README, "Resolution independence of alpha").
inline constexpr double kDefaultPoseTetQuality = 2.0;

/// Everything canonical_pose() needs besides the surface: the energy, the solver and its start.
struct CanonicalPoseOptions {
  double alpha = 5000.0;  ///< edge-spring weight of Eq. 4 (the paper's default)
  /// Form of the charge term. Default log: its stretch depends far less on how thin a shape is,
  /// and with it the default SCAPE poses are pose-invariant (README, "Pose invariance on SCAPE").
  energy::ChargeForm charge = energy::ChargeForm::log;
  /// Region charge added to Eq. 4 (weight 0 = off, the paper's energy); Newton solver only.
  energy::RegionChargeOptions region;
  /// "newton" (solve/newton_solver.hpp, written for this problem) or "ipopt" (the reference).
  /// Default Newton: with the defaults above, Ipopt's first steps leave the constraints far
  /// behind on some SCAPE poses and it did not finish mesh007 or mesh009 in 30-50 CPU minutes,
  /// where Newton converged in 98-263 s to the same energies (README, "Default solver since session 13").
  std::string solver = "newton";
  tet::TetrahedralizeOptions tet{.quality = kDefaultPoseTetQuality};  ///< the tet mesh's quality and repair
  SolveOptions solve;  ///< stopping rule and solver switches
  /// Pose guide (Newton only, energy/pose_guide.hpp): first at most 40 iterations with the surface
  /// pulled toward its landmark MDS canonical form (100 landmarks; pose-invariant) with this
  /// strength, then the paper's problem from there (the guided stage is a start, so it usually
  /// stops unconverged: GuideStage::converged). 0 = off: the solve starts from the input pose.
  double guide = 0.0;
  /// Keep the guide in the final solve instead of releasing it after the guided stage: the
  /// canonical pose then minimizes Eq. 4 plus the guide (not the paper's energy), so the limb
  /// directions follow the MDS form. An experiment: on SCAPE and on the example it made poses
  /// less alike, not more (README, "Pose invariance on SCAPE").
  bool guide_keep = false;
  /// Topological noise (Sec. 4.3): m x 2 pairs of surface vertices joined by extra springs (see
  /// energy::UnfoldingProblem); empty = none.
  Eigen::MatrixXi virtual_edges = Eigen::MatrixXi(0, 2);
  /// Coarse-to-fine start (Newton only): when the surface has more than twice this many vertices,
  /// first unfold its simplification to about this many vertices (same options), carry that
  /// canonical pose to the tet mesh through the coarse tets (tet::embed_in_tets), and start the
  /// solve there with barrier coarse_start_barrier; both levels use SolveOptions::
  /// convex_first_stage. When the carried pose leaves tets below eps even after smoothing (TetGen
  /// -pY slivers, fingers close together), or the coarse solve does not converge, the solve
  /// starts from the input pose (CoarseStage says which).
  /// 0 = off: start from the input pose.
  int coarse_start = 0;
  double coarse_start_barrier = 1e-4;  ///< barrier parameter the fine solve starts with after coarse_start
};

/// The coarse level of CanonicalPoseOptions::coarse_start.
struct CoarseStage {
  bool used = false;  ///< coarse_start was set and the surface had more vertices than it
  int vertices = 0, tets = 0;  ///< of the coarse tet mesh
  int iterations = 0, factorizations = 0;  ///< of the coarse solve
  bool converged = false;  ///< the coarse solve converged
  int outside = 0;         ///< fine tet-mesh vertices outside the coarse tets (extrapolated)
  int thin_tets = 0;       ///< fine tets the carried pose leaves at or below eps
  int thin_tets_left = 0;  ///< of those, still thin after local affine smoothing
  bool started_there = false;  ///< the final solve started from the carried pose (else from the input pose)
  double seconds = 0;      ///< simplify, tetrahedralize, solve and carry over; in seconds_solve
};

/// The guided first stage (CanonicalPoseOptions::guide). With guide_keep there is no separate
/// stage: used is true, iterations, factorizations and seconds_solve stay 0.
struct GuideStage {
  bool used = false;  ///< a guide was set
  int iterations = 0, factorizations = 0;  ///< of the guided stage
  bool converged = false;  ///< the guided stage converged (usually not: it is cut at 40 iterations)
  double seconds_mds = 0, seconds_solve = 0;  ///< both in CanonicalPoseResult::seconds_solve
};

/// The canonical pose and how it was reached.
struct CanonicalPoseResult {
  Eigen::MatrixXd V;       ///< n x 3 canonical pose of the input surface vertices, same order
  Eigen::MatrixXd V_tets;  ///< p x 3 canonical pose of the whole tet mesh (surface vertices first)
  Eigen::MatrixXd V_tets_rest;  ///< p x 3, the tet mesh's vertices before unfolding (same rows as V_tets)
  Eigen::MatrixXi T;       ///< k x 4 tets of the tet mesh used (rows of V_tets)
  std::string tet_path;    ///< which tetrahedralization path was taken
  double max_repair_displacement = 0;  ///< largest move of the self-intersection repair (input units)
  double bbox_diagonal = 0;  ///< of the input surface (its units), to read max_repair_displacement
  int repaired_vertices = 0;  ///< input vertices the repair moved
  int dropped_flat_tets = 0;  ///< zero-volume tets the tetrahedralizer returned (tet::TetrahedralizeResult)
  /// Surface vertices in no tet and at no solved vertex's input position: left where they were.
  int vertices_outside_tets = 0;
  /// Surface vertices in no tet that shared their input position with a vertex of the tets (a
  /// welded seam, a duplicate point): moved with it (tet::TetrahedralizeResult::isolated_stand_ins).
  int vertices_moved_with_a_duplicate = 0;
  /// The final solve, except that iterations and factorizations add those of the coarse level's
  /// solve and of the guided stage, and seconds adds coarse.seconds (the whole coarse stage) and
  /// guide.seconds_solve (not guide.seconds_mds).
  SolveResult solve;
  GuideStage guide;
  CoarseStage coarse;
  /// Eq. 5's largest |ring_i / l_i - 1| and Eq. 6's smallest vol_t / eps at the final state.
  double max_relative_volume_error = 0, min_tet_volume_over_eps = 0;
  int inverted_tets = 0;  ///< tets of negative volume at the final state (0 for a valid pose)
  double stretch_percent = 0;  ///< Eq. 7 with edge-graph geodesics
  double seconds_tetrahedralize = 0, seconds_solve = 0;  ///< wall time of the two stages
};

/// Canonical pose of the surface (V: n x 3, F: m x 3; any length unit, and the result's V and
/// V_tets are in the same). Throws unfold::Error on bad input or a failed stage; a solver that
/// does not converge returns with solve.converged = false.
CanonicalPoseResult canonical_pose(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                   const CanonicalPoseOptions& options = {});

}  // namespace unfold::solve
