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
  EXPECT_LE(r.max_relative_volume_error, 1e-6);  // the solver's constraint tolerance
  EXPECT_GE(r.min_tet_volume_over_eps, 1.0 - 1e-6);
  EXPECT_LT(r.solve.energy_final, r.solve.energy_initial);
  // Unfolding stretches the shape, but keeps it in one piece of about the same size.
  EXPECT_GT(r.stretch_percent, 1.0);
  EXPECT_LT(r.stretch_percent, 60.0);
}

// A surface with a split seam: half of vertex 0's faces use a coincident copy. The repair welds
// the copy onto vertex 0, so no tet uses it, but the input's faces still do: it must move with
// vertex 0 (it was left at its input position, and its faces became spikes 7.6 % of the output's
// bounding-box diagonal long).
TEST(CanonicalPose, AWeldedDuplicateMovesWithItsVertex) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  articulated_example(500, 3, V, F);
  const int n = static_cast<int>(V.rows());
  V.conservativeResize(n + 1, 3);
  V.row(n) = V.row(0);
  int uses = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) == 0 && uses++ % 2 == 1) F(f, k) = n;
  ASSERT_GE(uses, 4);
  const auto r = canonical_pose(V, F);
  ASSERT_TRUE(r.solve.converged) << r.solve.status;
  EXPECT_EQ(r.tet_path, "tetgen-after-repair");
  EXPECT_EQ(r.vertices_moved_with_a_duplicate, 1);
  EXPECT_EQ(r.vertices_outside_tets, 0);
  EXPECT_TRUE(r.V.row(n) == r.V.row(0));
  EXPECT_GT((r.V.row(0) - V.row(0)).norm(), 1e-3);  // vertex 0 did move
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

// The coarse-to-fine start solves a 400-vertex simplification first and carries its pose to the
// fine tets: the final solve starts there, needs fewer fine iterations than from the input pose,
// and reaches the same energy (issue 9's quality bar, 0.1 %) under the same constraints.
TEST(CanonicalPose, CoarseStartReachesTheSameEnergyInFewerFineIterations) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  articulated_example(2000, 3, V, F);
  unfold::solve::CanonicalPoseOptions options;
  const auto cold = canonical_pose(V, F, options);
  options.coarse_start = 400;
  const auto warm = canonical_pose(V, F, options);
  ASSERT_TRUE(cold.solve.converged) << cold.solve.status;
  ASSERT_TRUE(warm.solve.converged) << warm.solve.status;
  ASSERT_TRUE(warm.coarse.used);
  EXPECT_TRUE(warm.coarse.converged);
  EXPECT_TRUE(warm.coarse.started_there) << warm.coarse.thin_tets_left << " tets left thin";
  EXPECT_GT(warm.coarse.tets, 0);
  EXPECT_LT(warm.coarse.tets, cold.T.rows() / 2);
  const int fine_iterations = warm.solve.iterations - warm.coarse.iterations;
  EXPECT_LT(fine_iterations, cold.solve.iterations);
  EXPECT_LE(warm.solve.energy_final, cold.solve.energy_final + 1e-3 * std::abs(cold.solve.energy_final));
  EXPECT_LE(warm.max_relative_volume_error, 1e-6);
  EXPECT_EQ(warm.inverted_tets, 0);
  EXPECT_GE(warm.min_tet_volume_over_eps, 1.0 - 1e-6);
}

// Small surfaces (at most twice the coarse size) are solved directly.
TEST(CanonicalPose, CoarseStartSkipsSmallSurfaces) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  articulated_example(600, 2, V, F);
  unfold::solve::CanonicalPoseOptions options;
  options.coarse_start = 400;
  const auto r = canonical_pose(V, F, options);
  EXPECT_FALSE(r.coarse.used);
  EXPECT_TRUE(r.solve.converged);
}
