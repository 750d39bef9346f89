#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/pose_guide.hpp"
#include "unfold/mds/mds_canonical_form.hpp"
#include "unfold/metrics/surface_measures.hpp"
#include "unfold/solve/canonical_pose.hpp"

using unfold::energy::PoseGuide;

namespace {

// 30 points x, the last 25 (S) guided toward a bent copy t of themselves.
struct GuideCase {
  Eigen::VectorXd x = Eigen::VectorXd(90);
  std::vector<int> S;
  Eigen::MatrixXd t = Eigen::MatrixXd(25, 3);
  GuideCase() {
    for (int i = 0; i < 30; ++i) {
      x.segment<3>(3 * i) = Eigen::Vector3d(std::sin(1.3 * i), std::cos(0.7 * i), 0.1 * i);
      if (i < 5) continue;
      S.push_back(i);
      t.row(i - 5) = Eigen::RowVector3d(0.2 * i, std::sin(0.4 * i), 0.5 * std::cos(i));
    }
  }
};

}  // namespace

TEST(PoseGuide, GradientMatchesFiniteDifferences) {
  const GuideCase c;
  const auto& [x, S, t] = c;
  const PoseGuide guide(30, S, t, 3.0);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  guide.add_gradient(x, 1.0, g);
  ASSERT_GT(g.norm(), 1e-2);
  const Eigen::VectorXd fd =
      unfold::testing::central_difference_gradient([&](const Eigen::VectorXd& y) { return guide.energy(y); }, x);
  for (Eigen::Index i = 0; i < x.size(); ++i) EXPECT_NEAR(g[i], fd[i], 1e-6 * (1 + std::abs(g[i]))) << "dof " << i;
}

TEST(PoseGuide, IgnoresRigidMotionsAndVanishesOnTheTarget) {
  const GuideCase c;
  const auto& [x, S, t] = c;
  const PoseGuide guide(30, S, t, 2.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
  Eigen::VectorXd y = x;
  for (Eigen::Index i = 0; i < x.size() / 3; ++i) y.segment<3>(3 * i) = R * x.segment<3>(3 * i) + Eigen::Vector3d(4, -1, 2);
  EXPECT_GT(guide.energy(x), 1e-2);
  EXPECT_NEAR(guide.energy(y), guide.energy(x), 1e-10 * guide.energy(x));
  // The targets themselves, moved rigidly: no pull (the unweighted points anywhere).
  Eigen::VectorXd z = Eigen::VectorXd::Constant(x.size(), 7.0);
  for (Eigen::Index k = 0; k < t.rows(); ++k) z.segment<3>(3 * S[k]) = R * t.row(k).transpose() + Eigen::Vector3d(1, 1, 1);
  EXPECT_LT(guide.energy(z), 1e-20);
  EXPECT_FALSE(PoseGuide().active());
  EXPECT_EQ(PoseGuide().energy(x), 0.0);
  EXPECT_EQ(guide.hessian_diagonal(0), 0.0);
  EXPECT_DOUBLE_EQ(guide.hessian_diagonal(5), 2.0 / 25);
  EXPECT_THROW(PoseGuide(30, S, t, 0.0), unfold::Error);
  EXPECT_THROW(PoseGuide(30, S, t.topRows(3), 1.0), unfold::Error);
  EXPECT_THROW(PoseGuide(20, S, t, 1.0), unfold::Error);
}

// The guided start ends in a solution of the paper's problem (the guide released), as valid as
// one from the input pose.
TEST(PoseGuide, GuidedCanonicalPoseSolvesThePapersProblem) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::articulated_example(800, 3, V, F);
  unfold::solve::CanonicalPoseOptions o;
  o.solver = "newton";
  o.guide = 1.0;
  const auto r = unfold::solve::canonical_pose(V, F, o);
  EXPECT_TRUE(r.guide.used);
  EXPECT_GT(r.guide.iterations, 0);
  ASSERT_TRUE(r.solve.converged) << r.solve.status;
  EXPECT_GT(r.solve.iterations, r.guide.iterations);
  EXPECT_EQ(r.inverted_tets, 0);
  EXPECT_LE(r.max_relative_volume_error, 1e-6);  // the solver's constraint tolerance
  EXPECT_LT(r.solve.energy_final, r.solve.energy_initial);
  o.solver = "ipopt";
  EXPECT_THROW(unfold::solve::canonical_pose(V, F, o), unfold::Error);
}

// Kept in the final solve, the guide holds the canonical pose nearer its MDS form (up to a
// rigid motion) than the paper's energy alone does, and the pose is still valid. (Whether that
// makes poses more alike depends on the form: README, "Pose invariance on SCAPE".)
TEST(PoseGuide, KeptGuideHoldsThePoseNearItsMdsForm) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::articulated_example(800, 2, V, F);
  unfold::solve::CanonicalPoseOptions o;
  o.solver = "newton";
  const auto plain = unfold::solve::canonical_pose(V, F, o);
  ASSERT_TRUE(plain.solve.converged) << plain.solve.status;
  o.guide = 1.0;
  o.guide_keep = true;
  const auto kept = unfold::solve::canonical_pose(V, F, o);
  ASSERT_TRUE(kept.solve.converged) << kept.solve.status;
  EXPECT_TRUE(kept.guide.used);
  EXPECT_EQ(kept.guide.iterations, 0);  // no separate guided stage
  EXPECT_EQ(kept.inverted_tets, 0);
  EXPECT_LE(kept.max_relative_volume_error, 1e-6);
  unfold::mds::MdsOptions mds_options;
  mds_options.samples = 100;  // the guide's landmarks
  const Eigen::MatrixXd form = unfold::mds::mds_canonical_form(V, F, unfold::mds::MdsMethod::Landmark, mds_options);
  const double d_plain = unfold::metrics::pose_distance(form, plain.V, F, true);
  const double d_kept = unfold::metrics::pose_distance(form, kept.V, F, true);
  EXPECT_LT(d_kept, 0.8 * d_plain) << "plain " << d_plain << ", kept " << d_kept;

  o = {};
  o.solver = "newton";
  o.guide_keep = true;  // without a guide
  EXPECT_THROW(unfold::solve::canonical_pose(V, F, o), unfold::Error);
}
