#pragma once
// Signed tetrahedron volume and its exact first and second derivatives (Eqs. 5 and 6 are sums
// of these). vol(a, b, c, d) = (b - a) . ((c - a) x (d - a)) / 6, positive for the orientation
// the tetrahedralizer produces.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace unfold::energy {

/// Signed volume of the tet (a, b, c, d).
double tet_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  const Eigen::Vector3d& d);

/// Gradient of tet_volume with respect to (a, b, c, d), stacked as 12 entries (a_x, a_y, a_z, b_x, ...).
Eigen::Matrix<double, 12, 1> tet_volume_gradient(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c, const Eigen::Vector3d& d);

/// Hessian (12 x 12, symmetric, zero 3x3 diagonal blocks: volume is linear in each vertex).
Eigen::Matrix<double, 12, 12> tet_volume_hessian(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c, const Eigen::Vector3d& d);

/// Signed volumes of all tets: V n x 3, T k x 4 -> k values (units of V cubed).
Eigen::VectorXd tet_volumes(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T);

/// For every one of n vertices, the sum of `tet_values` (k) over the tets of T (k x 4) that contain it.
Eigen::VectorXd sum_over_one_rings(const Eigen::MatrixXi& T, const Eigen::VectorXd& tet_values, Eigen::Index n);

/// Eq. 5's left side: for every vertex, the summed volume of the tets that contain it (n values).
Eigen::VectorXd one_ring_volumes(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T);

}  // namespace unfold::energy
