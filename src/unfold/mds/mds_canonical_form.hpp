#pragma once
// MDS canonical forms of a mesh (the baselines of Sec. 2 and 4 of the paper): classical MDS and
// least-squares MDS [Elad and Kimmel 2003], landmark MDS [de Silva and Tenenbaum 2002], of the
// geodesic distances given by a callback. Keeps every input vertex, in order.
#include <Eigen/Core>
#include <string_view>

#include "unfold/common/source_distances.hpp"

namespace unfold::mds {

/// The MDS baseline: classical (Torgerson), least-squares (SMACOF) or landmark MDS.
enum class MdsMethod { Classical, LeastSquares, Landmark };

/// Sample count and SMACOF stopping rule of mds_canonical_form().
struct MdsOptions {
  /// Size of the MDS point set. A component with at most this many vertices uses all of them
  /// (dense distances); a larger one uses this many farthest-point samples. At least 4.
  int samples = 1000;
  /// LeastSquares: Guttman transforms at most (on the samples, and per vertex when placing the others)
  int smacof_iterations = 300;
  double smacof_tolerance = 1e-5;  ///< LeastSquares: relative stress change to stop at (both stages)
  unsigned seed = 0;               ///< start of the farthest-point sampling
  /// Topological noise for the heat-method overload: m x 2 vertex pairs that geodesics may jump
  /// along (geodesic::short_circuited, length = their distance in V). Empty = none.
  Eigen::MatrixXi virtual_edges = Eigen::MatrixXi(0, 2);
};

/// What an MDS canonical form was computed from (mds_canonical_form's optional `stats`).
struct MdsFormStats {
  int points = 0;                   ///< the MDS point set's size: min(samples, main_component_vertices) or fewer
  int main_component_vertices = 0;  ///< vertices embedded by MDS; the others ride along rigidly
};

/// The MDS canonical form of the surface V (n x 3), F (m x 3): an n x 3 matrix whose row i is input
/// vertex i, in the input's units (MDS preserves distances), centred at the origin.
///
/// The main component is embedded: the largest connected component of F (ties: the one holding
/// the lowest vertex id), narrowed to the vertices at finite callback distance from a start vertex
/// drawn with std::mt19937(seed) (so a solver that ignores degenerate faces and splits the
/// component further is handled too; should the start reach at most half of it, up to 4 other
/// starts are tried and the largest part kept).
/// - MDS point set: all its vertices when it has <= samples of them, else `samples`
///   farthest-point samples (farthest_point_samples, with the callback's distances).
/// - Classical: classical_mds of the point set's distance matrix (symmetrized).
///   Landmark: landmark MDS with the point set as landmarks. With the same point set the two
///   coincide (classical MDS on landmarks + de Silva-Tenenbaum triangulation); pass a smaller
///   `samples` for the few-landmark variant.
///   LeastSquares: SMACOF on the point set's distance matrix, started from its classical MDS.
/// - Every other vertex of the component is placed from its distances to the point set (an
///   interpolation; the point set itself keeps its embedding): Classical and Landmark by the
///   de Silva-Tenenbaum triangulation formula (landmark_mds); LeastSquares by
///   triangulate_from_landmarks on the SMACOF embedding, then refined by smacof_out_of_sample (each
///   vertex minimizes its own stress against the fixed samples, same iteration cap and tolerance as
///   SMACOF): triangulation alone is not a least-squares fit, and places the other vertices worse
///   than classical MDS does.
/// - Frame: principal axes of the component's embedding (x = largest variance), the x and y signs
///   making each axis' largest-magnitude coordinate positive, the z sign picked so that the form's
///   handedness matches the input's (the mirror image that fits V better by a proper rigid motion).
///   MDS defines a form only up to a reflection. On SCAPE mesh000..009 the landmark forms fall into
///   two groups of five that match each other only by a reflection, although a vote of geodesic
///   patches picks the same mirror image as this fit on all ten (README, "Pose consistency"): the
///   forms are thin sheets, which a reflection aligns better than a rotation. Compare MDS forms up
///   to reflections (pose_distance's allow_reflections, PcaOptions::allow_reflections).
/// Other components (and vertices in no triangle) are not embedded: they are carried along rigidly
/// by the best rigid motion taking the main component's input vertices onto its canonical form,
/// so they keep their input shape and relative placement. Finally everything is translated so the
/// mean of all n rows is 0. Deterministic for a given seed; no NaN.
///
/// The callback is called from largest-component vertices only: once per start tried for the main
/// component (1 to 5), then once per MDS point, plus once more with sampling for
/// farthest_point_samples' own start (the same vertex again when the first start reached the whole
/// component).
/// Time O(samples * (callback + n)) plus O(samples^3) for the eigensolver, plus for LeastSquares
/// O(samples^2 + n * samples) per iteration; memory O(n * samples): no n x n matrix.
/// Negative distances (numerical noise) count as 0.
/// Throws unfold::Error on an empty mesh, out-of-range face indices, samples < 4, a callback
/// result that is not an n-vector, or a non-finite distance inside the main component.
/// `stats`, when given, receives the point set's and the main component's sizes.
Eigen::MatrixXd mds_canonical_form(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, MdsMethod method,
                                   const SourceDistances& geodesics, const MdsOptions& options = {},
                                   MdsFormStats* stats = nullptr);

/// The same with heat-method geodesics on (V, F) (geodesic::HeatGeodesics, factorized once):
/// the canonical forms `unfold pose --method cmds|lsmds|lmds` computes.
Eigen::MatrixXd mds_canonical_form(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, MdsMethod method,
                                   const MdsOptions& options = {}, MdsFormStats* stats = nullptr);

/// "classical", "least-squares", "landmark".
const char* to_string(MdsMethod method);

/// Inverse of to_string; throws unfold::Error("unknown MDS method 'NAME'") otherwise.
MdsMethod mds_method_from_string(std::string_view name);

}  // namespace unfold::mds
