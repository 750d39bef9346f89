#pragma once
// Canonical-pose measures of Sec. 4.2.2 that need true surface geodesics: Eq. 7 stretch with the
// heat-method geodesic diameter, Eq. 8 geodesic approximation error A, and the shape extent.
// (Eq. 7 along mesh edges is metrics::stretch_percent in surface_measures.hpp.)
//
// Multi-component surfaces: Eq. 8 uses the largest component (most vertices) of the ORIGINAL
// surface and evaluates the canonical pose on the same vertices; the heat stretch takes each
// surface's own largest component (the same one unless faces degenerate in the canonical pose).
#include <Eigen/Core>
#include <vector>

namespace unfold::geodesic {
class HeatGeodesics;
}

namespace unfold::metrics {

/// Eq. 7 with g0, g1 the heat-method geodesic diameters of the original and of the canonical pose
/// (both n x 3, same faces F m x 3), in percent, each estimated by farthest-point sweeps (geodesic::heat_geodesic_diameter,
/// at most max(2, sweeps) heat solves per surface from the lowest vertex of the largest component).
double stretch_percent_heat(const Eigen::MatrixXd& V_original, const Eigen::MatrixXd& V_canonical,
                            const Eigen::MatrixXi& F, int sweeps = 4);
/// The same with the original's heat solver already built on the original's V and F; the
/// canonical pose V_canonical (n x 3) gets its own solver on F, which must be the faces that
/// solver was built on (nothing checks that).
double stretch_percent_heat(const geodesic::HeatGeodesics& heat_original, const Eigen::MatrixXd& V_canonical,
                            const Eigen::MatrixXi& F, int sweeps = 4);

/// Eq. 8 on given k x k matrices: || E/||E||_F - G/||G||_F ||_F, in [0, 2] (at most sqrt(2)
/// for the non-negative distance matrices of Eq. 8). A matrix with zero norm counts as the zero matrix (no
/// division). Throws unfold::Error on a size mismatch.
double normalized_matrix_difference(const Eigen::MatrixXd& E, const Eigen::MatrixXd& G);

/// Pairwise Euclidean distances (k x k, V's units) between the k rows `vertices` of V (n x 3).
Eigen::MatrixXd euclidean_distance_matrix(const Eigen::MatrixXd& V, const std::vector<int>& vertices);

/// Which geodesics Eq. 8 measures with.
enum class GeodesicMethod {
  heat,   ///< heat method (default; one solver, one solve per sample)
  exact,  ///< CGAL exact polyhedral geodesics (one exact solve per sample: small meshes only)
};

/// Samples, first sample and geodesics of geodesic_error().
struct GeodesicErrorOptions {
  int samples = 1000;    ///< farthest-point samples of the original surface
  int first = -1;        ///< first sample; -1 = lowest vertex of the largest component
  GeodesicMethod method = GeodesicMethod::heat;  ///< heat (fast) or exact (checks)
};

/// Eq. 8's A and the samples it was measured on (distances in the original's units).
struct GeodesicErrorResult {
  double value = 0.0;        ///< A of Eq. 8
  std::vector<int> samples;  ///< the sample vertices (fewer than asked when the component is smaller)
  double sample_radius = 0;  ///< covering radius of the samples on the original (geodesic)
  double max_geodesic = 0;   ///< largest entry of G
};

/// Eq. 8: G = geodesic distances on the ORIGINAL surface between farthest-point samples of the
/// original (selected with the same geodesics), E = Euclidean distances between the same vertices
/// in the canonical pose (V_original, V_canonical n x 3, F m x 3). Scale-free: A(c * V_canonical) = A(V_canonical). Each pair's geodesic is
/// measured once (from the later sample's solve, see FarthestPointSampling::distances).
GeodesicErrorResult geodesic_error(const Eigen::MatrixXd& V_original, const Eigen::MatrixXd& V_canonical,
                                   const Eigen::MatrixXi& F, const GeodesicErrorOptions& options = {});

/// Same with heat geodesics from a solver already built on the original (V_canonical n x 3 in
/// its vertex order; first = -1: lowest
/// vertex of the largest component).
GeodesicErrorResult geodesic_error(const geodesic::HeatGeodesics& heat_original, const Eigen::MatrixXd& V_canonical,
                                   int samples = 1000, int first = -1);

/// Axis-aligned bounding box of the vertices referenced by F (all vertices when F is empty).
struct Extent {
  Eigen::RowVector3d min = Eigen::RowVector3d::Zero(), max = Eigen::RowVector3d::Zero();
  Eigen::RowVector3d size() const { return max - min; }
  double diagonal() const { return (max - min).norm(); }
};
/// The Extent of V (n x 3) over the vertices F (m x 3, may be empty) references.
Extent extent(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

}  // namespace unfold::metrics
