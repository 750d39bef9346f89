#pragma once
// Scalar measures of a canonical pose against its original (Sec. 4.2).
#include <Eigen/Core>

namespace unfold::metrics {

/// Total area of the triangles F (m x 3) of V (n x 3), in V's units squared. Throws
/// unfold::Error for indices outside [0, n) or matrices of other widths.
double surface_area(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Eq. 7 in percent: 100 (g1 - g0) / g0 with g0, g1 the geodesic diameter before and after,
/// estimated by geodesic::edge_graph_diameter (a lower bound of the largest edge-path distance,
/// not exact geodesics); V_original and V_canonical n x 3 (the same vertices), F m x 3. 0 when g0 is 0.
double stretch_percent(const Eigen::MatrixXd& V_original, const Eigen::MatrixXd& V_canonical,
                       const Eigen::MatrixXi& F);

/// Pose consistency: aligned RMS vertex distance between two poses A and B (both n x 3, identity
/// correspondence; F m x 3 the faces of both),
/// divided by sqrt(surface area of `A`). Dimensionless. allow_reflections: the smaller of the
/// distances after the best proper and the best improper orthogonal alignment (for forms defined
/// only up to a reflection, as MDS forms are). Throws unfold::Error as surface_area, or when A's
/// area is 0 (the ratio would be infinite).
double pose_distance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXi& F,
                     bool allow_reflections = false);

}  // namespace unfold::metrics
