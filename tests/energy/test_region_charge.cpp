#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/region_charge.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/canonical_pose.hpp"

using unfold::energy::RegionChargeOptions;
using unfold::energy::UnfoldingProblem;

namespace {

UnfoldingProblem cube_problem_with_regions(double weight, int regions = 4, double width = 0.3) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(2, 0.3, V, T);
  UnfoldingProblem p(V, T, 50);
  RegionChargeOptions o;
  o.weight = weight;
  o.regions = regions;
  o.width = width;
  p.set_region_charge(o);
  return p;
}

Eigen::VectorXd off_rest(const UnfoldingProblem& p) {
  Eigen::VectorXd x = p.rest_dofs();
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.03 * std::sin(1.7 * i);
  return x;
}

}  // namespace

TEST(RegionCharge, GradientMatchesFiniteDifferences) {
  const UnfoldingProblem p = cube_problem_with_regions(2.0);
  ASSERT_TRUE(p.region_charge().active());
  EXPECT_EQ(p.region_charge().regions(), 4);
  const Eigen::VectorXd x = off_rest(p);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  p.region_charge().add_gradient(x, 1.0, g);
  ASSERT_GT(g.norm(), 1e-3);  // the term does push
  const Eigen::VectorXd fd = unfold::testing::central_difference_gradient(
      [&](const Eigen::VectorXd& y) { return p.region_charge().energy(y); }, x);
  for (Eigen::Index i = 0; i < x.size(); ++i) EXPECT_NEAR(g[i], fd[i], 1e-6 * (1 + std::abs(g[i]))) << "dof " << i;
}

// diag(d) (x) I_3 + U U^T, what the Newton solver factorizes and adds by Woodbury, is the exact
// Hessian: compare it with finite differences of the gradient, column by column.
TEST(RegionCharge, HessianPartsMatchFiniteDifferencesOfGradient) {
  const UnfoldingProblem p = cube_problem_with_regions(2.0);
  const Eigen::VectorXd x = off_rest(p);
  const double scale = 3.0;
  Eigen::VectorXd d;
  Eigen::MatrixXd U;
  p.region_charge().hessian_parts(x, scale, d, U);
  ASSERT_EQ(U.cols(), 16);
  const Eigen::Index m = x.size();
  Eigen::MatrixXd H = U * U.transpose();
  for (Eigen::Index i = 0; i < d.size(); ++i)
    for (int c = 0; c < 3; ++c) H(3 * i + c, 3 * i + c) += d[i];
  const Eigen::MatrixXd fd = unfold::testing::central_difference_jacobian(
      [&](const Eigen::VectorXd& y) {
        Eigen::VectorXd g = Eigen::VectorXd::Zero(m);
        p.region_charge().add_gradient(y, scale, g);
        return g;
      },
      x);
  EXPECT_LT((fd - H).cwiseAbs().maxCoeff(), 1e-5 * (1 + H.cwiseAbs().maxCoeff()));
}

// Rigid motions change nothing; scaling by s only adds the constant -beta log s, so the term
// pushes every region's spread up in proportion and the problem stays scale-free.
TEST(RegionCharge, InvariantToRigidMotionsAndScalesByAConstant) {
  const double beta = 1.5;
  const UnfoldingProblem p = cube_problem_with_regions(beta);
  const Eigen::VectorXd x = off_rest(p);
  const double E = p.region_charge().energy(x);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.4, -1.0, 2.5);
  Eigen::VectorXd moved = x, scaled = x;
  for (Eigen::Index i = 0; i < x.size() / 3; ++i) moved.segment<3>(3 * i) = R * x.segment<3>(3 * i) + t;
  scaled *= 2.0;
  EXPECT_NEAR(p.region_charge().energy(moved), E, 1e-10 * (1 + std::abs(E)));
  EXPECT_NEAR(p.region_charge().energy(scaled), E - beta * std::log(2.0), 1e-10 * (1 + std::abs(E)));
}

TEST(RegionCharge, OffByDefaultAndRejectsBadOptions) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(1, 0.0, V, T);
  UnfoldingProblem p(V, T, 50);
  EXPECT_FALSE(p.region_charge().active());
  const Eigen::VectorXd x = p.rest_dofs();
  EXPECT_EQ(p.region_charge().energy(x), 0.0);
  RegionChargeOptions bad;
  bad.weight = 1.0;
  bad.regions = 0;
  EXPECT_THROW(p.set_region_charge(bad), unfold::Error);
  bad.regions = 4;
  bad.width = 0.0;
  EXPECT_THROW(p.set_region_charge(bad), unfold::Error);
  bad.width = 0.2;
  bad.weight = -1.0;
  EXPECT_THROW(p.set_region_charge(bad), unfold::Error);
}

// The Newton solver takes the term (Hessian by Woodbury) and converges with the constraints held;
// the region measure ends lower than with Eq. 4 alone. Ipopt, which gets no Hessian for it,
// refuses it.
TEST(RegionCharge, NewtonConvergesAndLowersTheRegionMeasure) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::articulated_example(700, 4, V, F);
  unfold::solve::CanonicalPoseOptions options;
  options.solver = "newton";
  options.charge = unfold::energy::ChargeForm::log;
  const auto plain = unfold::solve::canonical_pose(V, F, options);
  options.region.weight = 5.0;
  const auto region = unfold::solve::canonical_pose(V, F, options);
  ASSERT_TRUE(plain.solve.converged) << plain.solve.status;
  ASSERT_TRUE(region.solve.converged) << region.solve.status;
  EXPECT_LE(region.max_relative_volume_error, 1e-6);
  EXPECT_EQ(region.inverted_tets, 0);
  EXPECT_GE(region.min_tet_volume_over_eps, 1.0 - 1e-6);
  // Region moments of the surface, in soft regions of the input surface's edge graph (both
  // outputs keep the input's vertices in order): lower E_R means more spread-out regions.
  std::vector<std::pair<int, int>> pairs;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      pairs.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  Eigen::MatrixXi edges(pairs.size(), 2);
  Eigen::VectorXd lengths(pairs.size());
  for (size_t e = 0; e < pairs.size(); ++e) {
    edges.row(e) << pairs[e].first, pairs[e].second;
    lengths[e] = (V.row(pairs[e].first) - V.row(pairs[e].second)).norm();
  }
  auto flat = [](const Eigen::MatrixXd& P) {
    Eigen::VectorXd x(3 * P.rows());
    for (Eigen::Index i = 0; i < P.rows(); ++i) x.segment<3>(3 * i) = P.row(i).transpose();
    return x;
  };
  RegionChargeOptions measure;
  measure.weight = 1.0;
  const unfold::energy::RegionCharge regions(flat(V), edges, lengths, Eigen::VectorXd::Ones(V.rows()), measure);
  // This shows the solve lowers the region measure, not that the regions spread beyond a uniform
  // stretch: a stretch by s lowers it by log s for any number of regions, and here (session 34)
  // the gain, 0.310, is what the whole shape's moment alone explains (0.315). Printed for the
  // README, which says so.
  EXPECT_LT(regions.energy(flat(region.V)), regions.energy(flat(plain.V)) - 0.02);
  auto log_moment = [](const Eigen::MatrixXd& P) {
    const Eigen::RowVector3d c = P.colwise().mean();
    return std::log((P.rowwise() - c).squaredNorm() / static_cast<double>(P.rows()));
  };
  std::printf("region measure gain %.3f, a uniform stretch to the same whole-shape moment %.3f\n",
              regions.energy(flat(plain.V)) - regions.energy(flat(region.V)),
              0.5 * (log_moment(region.V) - log_moment(plain.V)));
  options.solver = "ipopt";
  EXPECT_THROW(unfold::solve::canonical_pose(V, F, options), unfold::Error);
}
