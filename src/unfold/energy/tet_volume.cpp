#include "unfold/energy/tet_volume.hpp"

namespace unfold::energy {
namespace {

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

double tet_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  const Eigen::Vector3d& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

Eigen::Matrix<double, 12, 1> tet_volume_gradient(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, e3 = d - a;
  Eigen::Matrix<double, 12, 1> g;
  g.segment<3>(3) = e2.cross(e3) / 6.0;
  g.segment<3>(6) = e3.cross(e1) / 6.0;
  g.segment<3>(9) = e1.cross(e2) / 6.0;
  g.segment<3>(0) = -(g.segment<3>(3) + g.segment<3>(6) + g.segment<3>(9));
  return g;
}

Eigen::Matrix<double, 12, 12> tet_volume_hessian(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  // With e_k = x_k - a, vol = e1 . (e2 x e3) / 6 is trilinear; block (k, l) of the Hessian in
  // the e's is +-[e_m]x / 6 for the third index m, and a enters every e_k with sign -1.
  const Eigen::Vector3d e[3] = {b - a, c - a, d - a};
  Eigen::Matrix<double, 9, 9> He = Eigen::Matrix<double, 9, 9>::Zero();
  He.block<3, 3>(0, 3) = -cross_matrix(e[2]) / 6.0;  // d(grad_e1)/d(e2)
  He.block<3, 3>(0, 6) = cross_matrix(e[1]) / 6.0;   // d(grad_e1)/d(e3)
  He.block<3, 3>(3, 6) = -cross_matrix(e[0]) / 6.0;  // d(grad_e2)/d(e3)
  He.block<3, 3>(3, 0) = He.block<3, 3>(0, 3).transpose();
  He.block<3, 3>(6, 0) = He.block<3, 3>(0, 6).transpose();
  He.block<3, 3>(6, 3) = He.block<3, 3>(3, 6).transpose();
  Eigen::Matrix<double, 12, 12> H = Eigen::Matrix<double, 12, 12>::Zero();
  H.block<9, 9>(3, 3) = He;
  for (int l = 0; l < 3; ++l) {
    Eigen::Matrix3d column_sum = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 3; ++k) column_sum += He.block<3, 3>(3 * k, 3 * l);
    H.block<3, 3>(0, 3 + 3 * l) = -column_sum;
    H.block<3, 3>(3 + 3 * l, 0) = -column_sum.transpose();
  }
  // H(a, a) = sum of all blocks of He = 0 because He's off-diagonal blocks cancel pairwise.
  return H;
}

Eigen::VectorXd tet_volumes(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T) {
  Eigen::VectorXd vol(T.rows());
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    vol[t] = tet_volume(V.row(T(t, 0)), V.row(T(t, 1)), V.row(T(t, 2)), V.row(T(t, 3)));
  return vol;
}

Eigen::VectorXd sum_over_one_rings(const Eigen::MatrixXi& T, const Eigen::VectorXd& tet_values, Eigen::Index n) {
  Eigen::VectorXd ring = Eigen::VectorXd::Zero(n);
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int k = 0; k < 4; ++k) ring[T(t, k)] += tet_values[t];
  return ring;
}

Eigen::VectorXd one_ring_volumes(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T) {
  return sum_over_one_rings(T, tet_volumes(V, T), V.rows());
}

}  // namespace unfold::energy
