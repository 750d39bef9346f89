#pragma once
// Test shapes for the alignment and correspondence tests (tests/align only).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "test_helpers.hpp"

namespace unfold::testing::align {

/// Unit icosphere: 12 vertices subdivided `levels` times (10 * 4^levels + 2 vertices).
inline void icosphere(int levels, Eigen::MatrixXd& V, Eigen::MatrixXi& F) { unfold::testing::unit_icosphere(levels, V, F); }

/// A bumpy ellipsoid with semi-axes about 3, 2, 1.2 along x, y, z, egg-shaped along every axis and
/// with a few bumps: no rotation or reflection maps it onto itself (chiral, no symmetries).
inline void bumpy_ellipsoid(int levels, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  icosphere(levels, V, F);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const double x = V(i, 0), y = V(i, 1), z = V(i, 2);
    const double bump = 1.0 + 0.05 * std::sin(5 * x + 2 * y + 1) * std::cos(3 * z);
    V(i, 0) = bump * 3.0 * x * (1.0 + 0.12 * x);
    V(i, 1) = bump * 2.0 * y * (1.0 + 0.10 * y);
    V(i, 2) = bump * 1.2 * z * (1.0 + 0.15 * z);
  }
}

/// A uniformly random rotation.
inline Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

/// V moved by x -> R x + t (rows are points).
inline Eigen::MatrixXd moved(const Eigen::MatrixXd& V, const Eigen::Matrix3d& R, const Eigen::RowVector3d& t) {
  return (V * R.transpose()).rowwise() + t;
}

struct Shape {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
};
/// The shared asymmetric test shape: bumpy_ellipsoid(3), 642 vertices, built once.
inline const Shape& test_shape() {
  static const Shape s = [] {
    Shape r;
    bumpy_ellipsoid(3, r.V, r.F);
    return r;
  }();
  return s;
}

}  // namespace unfold::testing::align
