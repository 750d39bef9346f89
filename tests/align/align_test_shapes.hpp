#pragma once
// Test shapes for the alignment and correspondence tests (tests/align only).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

namespace unfold::testing::align {

/// Unit icosphere: 12 vertices subdivided `levels` times (10 * 4^levels + 2 vertices).
inline void icosphere(int levels, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  const double p = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> verts = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
                                        {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  for (auto& v : verts) v.normalize();
  std::vector<Eigen::Vector3i> faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                        {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                        {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                        {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      verts.push_back((verts[a] + verts[b]).normalized());
      const int id = static_cast<int>(verts.size()) - 1;
      midpoint.emplace(key, id);
      return id;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& f : faces) {
      const int a = mid(f[0], f[1]), b = mid(f[1], f[2]), c = mid(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    faces = std::move(next);
  }
  V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (size_t i = 0; i < verts.size(); ++i) V.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) F.row(static_cast<Eigen::Index>(i)) = faces[i].transpose();
}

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

}  // namespace unfold::testing::align
