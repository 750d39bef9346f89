#include <gtest/gtest.h>

#include "unfold/example/articulated_shape.hpp"
#include "unfold/metrics/surface_measures.hpp"
#include "unfold/solve/canonical_pose.hpp"

using unfold::solve::canonical_pose;

namespace {
void small_example(int vertices, unsigned pose, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  unfold::example::ArticulatedShapeOptions o;
  o.target_vertices = vertices;
  o.pose_seed = pose;
  unfold::example::articulated_shape(o, V, F);
}
}  // namespace

TEST(CanonicalPose, KeepsVerticesAndSatisfiesConstraints) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  small_example(800, 3, V, F);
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
  small_example(600, 2, V, F);
  const double s = 37.0;
  const auto a = canonical_pose(V, F);
  const auto b = canonical_pose(s * V, F);
  ASSERT_TRUE(a.solve.converged && b.solve.converged);
  ASSERT_EQ(a.T.rows(), b.T.rows());
  EXPECT_LT((b.V - s * a.V).norm(), 1e-6 * (s * a.V).norm());
  EXPECT_NEAR(a.stretch_percent, b.stretch_percent, 1e-4);
}

// Continuation solves at alpha / 2 first, then at alpha from there: the result must be a solution
// of the problem at alpha (both solvers agree on its energy, the constraints hold), stretched
// less than the soft stage's.
TEST(CanonicalPose, ContinuationEndsAtASolutionOfTheProblemAtAlpha) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  small_example(700, 5, V, F);
  unfold::solve::CanonicalPoseOptions o;
  o.continuation = 0.5;
  o.solver = "newton";
  const auto newton = canonical_pose(V, F, o);
  ASSERT_TRUE(newton.continuation.converged) << newton.continuation.status;
  ASSERT_TRUE(newton.solve.converged) << newton.solve.status;
  EXPECT_EQ(newton.inverted_tets, 0);
  EXPECT_LE(newton.max_relative_volume_error, 1e-6);
  EXPECT_GE(newton.min_tet_volume_over_eps, 1.0 - 1e-6);
  EXPECT_GT(newton.solve.iterations, newton.continuation.iterations);  // both stages counted
  // The soft stage has the lower energy (weaker springs), the final one is back at alpha.
  EXPECT_LT(newton.continuation.energy_final, newton.solve.energy_final);
  o.solver = "ipopt";
  const auto ipopt = canonical_pose(V, F, o);
  ASSERT_TRUE(ipopt.solve.converged) << ipopt.solve.status;
  EXPECT_NEAR(newton.solve.energy_final, ipopt.solve.energy_final, 1e-3 * std::abs(ipopt.solve.energy_final));
  // The same pose up to a rigid motion (the solvers fix rotations differently).
  const Eigen::VectorXd from_first_newton = (newton.V.rowwise() - newton.V.row(0)).rowwise().norm();
  const Eigen::VectorXd from_first_ipopt = (ipopt.V.rowwise() - ipopt.V.row(0)).rowwise().norm();
  EXPECT_LT((from_first_newton - from_first_ipopt).norm(), 1e-2 * from_first_ipopt.norm());
  EXPECT_NEAR(newton.solve.energy_initial, canonical_pose(V, F).solve.energy_initial, 1e-12);
}
