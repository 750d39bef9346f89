#pragma once
// Scalar measures of a canonical pose against its original (Sec. 4.2).
#include <Eigen/Core>

namespace unfold::metrics {

/// Total area of the triangles F of V (units^2).
double surface_area(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Eq. 7: 100 (g1 - g0) / g0 with g0, g1 the largest geodesic distance before and after.
double stretch_percent(const Eigen::MatrixXd& V_original, const Eigen::MatrixXd& V_canonical,
                       const Eigen::MatrixXi& F);

/// Pose consistency: aligned RMS vertex distance between two poses with identity correspondence,
/// divided by sqrt(surface area of `A`). Dimensionless. allow_reflections: the smaller of the
/// distances after the best proper and the best improper orthogonal alignment (for forms defined
/// only up to a reflection, as MDS forms are).
double pose_distance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXi& F,
                     bool allow_reflections = false);

}  // namespace unfold::metrics
