#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "unfold/metrics/surface_measures.hpp"
#include "unfold/solve/canonical_pose.hpp"

using unfold::solve::canonical_pose;

using unfold::testing::articulated_example;

TEST(CanonicalPose, KeepsVerticesAndSatisfiesConstraints) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  articulated_example(800, 3, V, F);
  const auto r = canonical_pose(V, F);
  ASSERT_TRUE(r.solve.converged) << r.solve.status;
  EXPECT_EQ(r.V.rows(), V.rows());
  EXPECT_EQ(r.inverted_tets, 0);
  EXPECT_LE(r.max_relative_volume_error, 1e-4);
  EXPECT_GE(r.min_tet_volume_over_eps, 1.0 - 1e-6);
  EXPECT_LT(r.solve.energy_final, r.solve.energy_initial);
  // Unfolding stretches the shape, but keeps it in one piece of about the same size.
  EXPECT_GT(r.stretch_percent, 1.0);
  EXPECT_LT(r.stretch_percent, 60.0);
}

TEST(CanonicalPose, ScalingTheInputScalesTheOutputExactly) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  articulated_example(600, 2, V, F);
  const double s = 37.0;
  const auto a = canonical_pose(V, F);
  const auto b = canonical_pose(s * V, F);
  ASSERT_TRUE(a.solve.converged && b.solve.converged);
  ASSERT_EQ(a.T.rows(), b.T.rows());
  EXPECT_LT((b.V - s * a.V).norm(), 1e-6 * (s * a.V).norm());
  EXPECT_NEAR(a.stretch_percent, b.stretch_percent, 1e-4);
}
