#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/tet_volume.hpp"
#include "unfold/energy/unfolding_problem.hpp"

using unfold::energy::ChargeWeighting;
using unfold::energy::UnfoldingProblem;

TEST(UnfoldingProblem, RestStateSatisfiesConstraintsAndHasZeroSpringEnergy) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(3, 0.3, V, T);
  UnfoldingProblem p(V, T, 5000);
  const auto r = p.check_constraints(p.rest_dofs());
  EXPECT_LT(r.max_relative_volume_error, 1e-12);
  EXPECT_EQ(r.inverted_tets, 0);
  EXPECT_NEAR(r.min_tet_volume_over_eps, 100.0, 1e-9);
  EXPECT_LT(r.centroid_offset, 1e-12);
  EXPECT_NEAR(p.spring_energy(p.rest_dofs()), 0.0, 1e-20);
  EXPECT_NEAR(p.rest_tet_volumes().sum(), 1.0, 1e-12);  // normalized by total volume
}

TEST(UnfoldingProblem, GradientMatchesFiniteDifferences) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(2, 0.3, V, T);
  for (const auto charge : {ChargeWeighting::vertex, ChargeWeighting::volume}) {
    UnfoldingProblem p(V, T, 50, Eigen::MatrixXi(0, 2), charge);
    Eigen::VectorXd x = p.rest_dofs();
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.03 * std::sin(1.7 * i);  // off the rest state
    Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
    p.add_energy_gradient(x, 1.0, g);
    const double h = 1e-6;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      Eigen::VectorXd xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      EXPECT_NEAR(g[i], (p.energy(xp) - p.energy(xm)) / (2 * h), 1e-6 * (1 + std::abs(g[i])))
          << "dof " << i << " charge " << unfold::energy::to_string(charge);
    }
  }
}

// Volume charges are each vertex's share of the volume: they sum to 1, the rest state has its
// charge-weighted centroid at 0, and the charge term approximates the second moment of the
// volume, whatever the resolution. A unit cube has (1/V) int ||x - c||^2 dV = 3 / 12 = 0.25; the
// lattice vertices' plain mean overweights the boundary, where most vertices of a coarse lattice are.
TEST(UnfoldingProblem, VolumeChargesApproximateTheSecondMomentAtAnyResolution) {
  for (const int cells : {2, 4, 8}) {
    Eigen::MatrixXd V;
    Eigen::MatrixXi T;
    unfold::testing::cube_tet_mesh(cells, 0.0, V, T);
    const UnfoldingProblem volume(V, T, 50, Eigen::MatrixXi(0, 2), ChargeWeighting::volume);
    const UnfoldingProblem vertex(V, T, 50);
    EXPECT_NEAR(volume.charges().sum(), 1.0, 1e-12);
    EXPECT_GT(volume.charges().maxCoeff(), 1.5 * volume.charges().minCoeff());  // corners carry less
    EXPECT_LT(volume.check_constraints(volume.rest_dofs()).centroid_offset, 1e-12);
    const double moment_volume = -2.0 * volume.charge_energy(volume.rest_dofs());
    const double moment_vertex = -2.0 * vertex.charge_energy(vertex.rest_dofs());
    // Lumped volume charges converge at second order in the cell size h, plain vertex charges at
    // first order (their mean is exactly 0.25 + h / 2 on this lattice).
    const double h = 1.0 / cells;
    EXPECT_LE(std::abs(moment_volume - 0.25), 0.51 * h * h) << cells << " cells";
    EXPECT_NEAR(moment_vertex - 0.25, 0.5 * h, 1e-9) << cells << " cells";
  }
}

TEST(UnfoldingProblem, ParsesChargeWeightings) {
  EXPECT_EQ(unfold::energy::charge_weighting_from_string("volume"), ChargeWeighting::volume);
  EXPECT_EQ(unfold::energy::charge_weighting_from_string("vertex"), ChargeWeighting::vertex);
  EXPECT_THROW(unfold::energy::charge_weighting_from_string("mass"), unfold::Error);
}

TEST(UnfoldingProblem, NormalizationIsScaleInvariant) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(2, 0.3, V, T);
  UnfoldingProblem a(V, T, 5000), b(V * 37.5, T, 5000);
  EXPECT_LT((a.rest_dofs() - b.rest_dofs()).norm(), 1e-12);
  EXPECT_LT((a.edge_weights() - b.edge_weights()).norm(), 1e-9 * a.edge_weights().norm());
  Eigen::VectorXd x = a.rest_dofs() * 1.1;
  EXPECT_NEAR(a.energy(x), b.energy(x), 1e-9);
  EXPECT_LT((b.positions(x) - 37.5 * a.positions(x)).norm(), 1e-9 * b.positions(x).norm());
}

TEST(UnfoldingProblem, RejectsInvertedTets) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(1, 0.0, V, T);
  std::swap(T(0, 2), T(0, 3));
  EXPECT_THROW(UnfoldingProblem(V, T, 5000), unfold::Error);
}
