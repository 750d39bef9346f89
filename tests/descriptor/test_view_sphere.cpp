// Tests of the CM-BOF view sphere (src/unfold/descriptor/view_sphere): the 66 viewpoints and the
// 24 octahedral rotations acting on them.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <set>

#include "unfold/descriptor/view_sphere.hpp"

using namespace unfold::descriptor;

TEST(ViewSphere, ViewpointsAreUnitDistinctAndOrdered) {
  const Eigen::Matrix<double, 66, 3> P = cmbof_viewpoints();
  for (int v = 0; v < 66; ++v) EXPECT_NEAR(P.row(v).norm(), 1.0, 1e-15) << v;
  double min_distance = 10.0;
  for (int v = 0; v < 66; ++v)
    for (int w = v + 1; w < 66; ++w) min_distance = std::min(min_distance, (P.row(v) - P.row(w)).norm());
  // Nearest neighbours on the twice-subdivided octahedron are about 22.5 degrees apart.
  EXPECT_GT(min_distance, 0.3);
  // 0..5: +x, -x, +y, -y, +z, -z.
  for (int v = 0; v < 6; ++v) {
    Eigen::RowVector3d u = Eigen::RowVector3d::Zero();
    u(v / 2) = v % 2 == 0 ? 1.0 : -1.0;
    EXPECT_EQ(P.row(v), u);
  }
  // 6..17: (+-1, +-1, 0) / sqrt 2 and permutations; first is the edge (+x, +y).
  const double h = std::sqrt(0.5);
  EXPECT_NEAR((P.row(6) - Eigen::RowVector3d(h, h, 0)).norm(), 0.0, 1e-15);
  for (int v = 6; v < 18; ++v) EXPECT_EQ((P.row(v).array().abs() > 0.5).count(), 2) << v;
  // 18..65: 24 of type (1 + 1/sqrt2, 1/sqrt2, 0)-ish and 24 of type (2, 1, 1)-ish directions.
  int with_zero = 0;
  for (int v = 18; v < 66; ++v) with_zero += (P.row(v).array().abs() < 1e-12).count() == 1;
  EXPECT_EQ(with_zero, 24);
}

TEST(ViewSphere, RotationsAreTheOctahedralGroup) {
  const auto R = cmbof_rotations();
  ASSERT_EQ(R.size(), 24u);
  EXPECT_EQ(R[0], Eigen::Matrix3d::Identity());
  for (std::size_t k = 0; k < R.size(); ++k) {
    EXPECT_EQ(R[k] * R[k].transpose(), Eigen::Matrix3d::Identity());
    EXPECT_EQ(R[k].determinant(), 1.0);
    for (std::size_t l = 0; l < k; ++l) EXPECT_NE(R[k], R[l]);
  }
}

TEST(ViewSphere, PermutationsAreExactBijections) {
  const Eigen::Matrix<double, 66, 3> P = cmbof_viewpoints();
  const auto R = cmbof_rotations();
  const auto perms = cmbof_view_permutations();
  ASSERT_EQ(perms.size(), 24u);
  std::set<std::array<int, 66>> distinct;
  for (std::size_t k = 0; k < perms.size(); ++k) {
    std::array<bool, 66> hit{};
    for (int v = 0; v < 66; ++v) {
      const int w = perms[k][v];
      ASSERT_GE(w, 0);
      ASSERT_LT(w, 66);
      EXPECT_FALSE(hit[w]) << "rotation " << k << " maps two viewpoints to " << w;
      hit[w] = true;
      EXPECT_LT((R[k] * P.row(v).transpose() - P.row(w).transpose()).norm(), 1e-15) << k << " " << v;
      if (k == 0) EXPECT_EQ(w, v);
    }
    distinct.insert(perms[k]);
  }
  EXPECT_EQ(distinct.size(), 24u);
  // Closed under composition (a group).
  for (const auto& p : perms)
    for (const auto& q : perms) {
      std::array<int, 66> pq{};
      for (int v = 0; v < 66; ++v) pq[v] = p[q[v]];
      EXPECT_TRUE(distinct.count(pq));
    }
}

TEST(ViewSphere, UpVectorsFollowTheRotations) {
  const Eigen::Matrix<double, 66, 3> P = cmbof_viewpoints(), U = cmbof_view_up_vectors();
  const auto R = cmbof_rotations();
  const auto perms = cmbof_view_permutations();
  for (int v = 0; v < 66; ++v) {
    EXPECT_NEAR(U.row(v).norm(), 1.0, 1e-14);
    EXPECT_NEAR(U.row(v).dot(P.row(v)), 0.0, 1e-14);
  }
  for (std::size_t k = 0; k < R.size(); ++k)
    for (int v = 0; v < 66; ++v) {
      const int w = perms[k][v];
      const double c = U.row(w).dot((R[k] * U.row(v).transpose()).transpose());
      // A multiple of 90 degrees about the viewpoint; the identity for the 48 level-2 viewpoints,
      // whose only stabilizing rotation is the identity.
      const double nearest = std::round(c);
      EXPECT_NEAR(c, nearest, 1e-12) << k << " " << v;
      if (v >= 18) EXPECT_NEAR(c, 1.0, 1e-12) << k << " " << v;
    }
}
