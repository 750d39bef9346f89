#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/tet_volume.hpp"
#include "unfold/energy/unfolding_problem.hpp"

using unfold::energy::ChargeForm;
using unfold::energy::UnfoldingProblem;

// Eq. 5's one-ring volumes, the spring weights and the constraint check against values worked
// out by hand on the unit cube's 6 Kuhn tets (each of volume 1/6, all around the diagonal 0-7):
// every other check of Eq. 5 compares sum_over_one_rings with itself.
TEST(UnfoldingProblem, OneRingVolumesSpringWeightsAndConstraintsHaveTheirClosedForms) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(1, 0.0, V, T);
  ASSERT_EQ(T.rows(), 6);
  // Vertices 0 and 7 lie in all six tets, each other corner in two.
  const Eigen::VectorXd ring = unfold::energy::one_ring_volumes(V, T);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(ring[i], i == 0 || i == 7 ? 1.0 : 1.0 / 3.0, 1e-15) << "vertex " << i;
  const Eigen::VectorXd values = Eigen::VectorXd::LinSpaced(6, 1.0, 6.0);
  EXPECT_DOUBLE_EQ(unfold::energy::sum_over_one_rings(T, values, 8).sum(), 4.0 * values.sum());
  for (ChargeForm form : {ChargeForm::linear, ChargeForm::log}) {
    const double alpha = 50, kappa_alpha = unfold::energy::alpha_calibration(form) * alpha;
    UnfoldingProblem p(V, T, alpha, Eigen::MatrixXi(0, 2), form);
    for (int i = 0; i < 8; ++i) EXPECT_NEAR(p.rest_one_ring_volumes()[i], ring[i], 1e-15);  // L = 1
    EXPECT_NEAR(p.epsilon(), 1.0 / 600.0, 1e-17);
    // w_e = kappa alpha V_e / (V r_e^2), V_e a sixth of the volume of the tets around e: the
    // diagonal 0-7 (in all six, length sqrt 3) has V_e = 1/6, so w = kappa alpha / 18; a cube edge
    // (in two tets, length 1) has V_e = 1/18.
    const Eigen::MatrixXi& E = p.edges();
    int checked = 0;
    for (Eigen::Index e = 0; e < E.rows(); ++e) {
      const int a = std::min(E(e, 0), E(e, 1)), b = std::max(E(e, 0), E(e, 1));
      if (a == 0 && b == 7) {
        EXPECT_NEAR(p.edge_weights()[e], kappa_alpha / 18.0, 1e-12 * kappa_alpha);
        ++checked;
      } else if (a == 0 && (b == 1 || b == 2 || b == 4)) {
        EXPECT_NEAR(p.edge_weights()[e], kappa_alpha / 18.0, 1e-12 * kappa_alpha);
        ++checked;
      }
    }
    EXPECT_EQ(checked, 4);
    // A stretch by 1.1 about the centroid: every spring at 1.1 its rest length, so the spring
    // energy is 0.5 sum w_e (0.1 r_e)^2 = 0.005 kappa alpha (the weights sum to kappa alpha / r_e^2).
    const Eigen::VectorXd x = 1.1 * p.rest_dofs();
    EXPECT_NEAR(p.spring_energy(x), 0.005 * kappa_alpha, 1e-12 * kappa_alpha);
    EXPECT_NEAR(p.spring_energy(p.rest_dofs()), 0.0, 1e-20);
    const double I = x.squaredNorm() / 8;
    EXPECT_NEAR(p.charge_energy(x), form == ChargeForm::linear ? -0.5 * I : -0.5 * std::log(I), 1e-14);
    // Volumes grow by 1.331 = 1.1^3.
    const auto r = p.check_constraints(x);
    EXPECT_NEAR(r.max_relative_volume_error, 0.331, 1e-12);
    EXPECT_NEAR(r.min_tet_volume_over_eps, 133.1, 1e-9);
    EXPECT_EQ(r.inverted_tets, 0);
    const auto rest = p.check_constraints(p.rest_dofs());
    EXPECT_LT(rest.max_relative_volume_error, 1e-15);
    EXPECT_NEAR(rest.min_tet_volume_over_eps, 100.0, 1e-12);
    EXPECT_EQ(p.check_constraints(-p.rest_dofs()).inverted_tets, 6);  // a point reflection inverts all
  }
}

TEST(UnfoldingProblem, GradientMatchesFiniteDifferences) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(2, 0.3, V, T);
  for (ChargeForm form : {ChargeForm::linear, ChargeForm::log}) {
    UnfoldingProblem p(V, T, 50, Eigen::MatrixXi(0, 2), form);
    Eigen::VectorXd x = p.rest_dofs();
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.03 * std::sin(1.7 * i);  // off the rest state
    Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
    p.add_energy_gradient(x, 1.0, g);
    const Eigen::VectorXd fd =
        unfold::testing::central_difference_gradient([&](const Eigen::VectorXd& y) { return p.energy(y); }, x);
    for (Eigen::Index i = 0; i < x.size(); ++i)
      EXPECT_NEAR(g[i], fd[i], 1e-6 * (1 + std::abs(g[i]))) << unfold::energy::charge_form_name(form) << " dof " << i;
  }
}

// Both solvers assemble the spring Hessian from spring_hessian_block: +K on the two diagonal
// blocks, -K off the diagonal. Assembled, it must be the Jacobian of the spring gradient; with
// compression = false it must only add curvature (its block minus the exact one is positive
// semidefinite: only the compressed edges' negative transverse term goes) and keep
// every stretched edge's block as it is.
TEST(UnfoldingProblem, SpringHessianBlocksAreTheGradientsJacobian) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(2, 0.3, V, T);
  UnfoldingProblem p(V, T, 50);
  Eigen::VectorXd x = p.rest_dofs();
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.05 * std::sin(1.3 * i);  // some edges compressed
  const Eigen::Index n = x.size();
  auto assembled = [&](bool compression) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index e = 0; e < p.edges().rows(); ++e) {
      const int i = p.edges()(e, 0), j = p.edges()(e, 1);
      const Eigen::Matrix3d K = p.spring_hessian_block(e, x, 2.0, compression);
      H.block<3, 3>(3 * i, 3 * i) += K;
      H.block<3, 3>(3 * j, 3 * j) += K;
      H.block<3, 3>(3 * i, 3 * j) -= K;
      H.block<3, 3>(3 * j, 3 * i) -= K;
    }
    return H;
  };
  const Eigen::MatrixXd H = assembled(true);
  const Eigen::MatrixXd fd = unfold::testing::central_difference_jacobian(
      [&](const Eigen::VectorXd& y) {
        Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
        p.add_spring_gradient(y, 2.0, g);
        return g;
      },
      x);
  EXPECT_LT((H - fd).cwiseAbs().maxCoeff(), 1e-6 * (1 + H.cwiseAbs().maxCoeff()));
  int compressed = 0;
  for (Eigen::Index e = 0; e < p.edges().rows(); ++e) {
    const double len = (x.segment<3>(3 * p.edges()(e, 0)) - x.segment<3>(3 * p.edges()(e, 1))).norm();
    const Eigen::Matrix3d dropped = p.spring_hessian_block(e, x, 2.0, true) - p.spring_hessian_block(e, x, 2.0, false);
    if (len >= p.edge_rest_lengths()[e]) {
      EXPECT_EQ(dropped.cwiseAbs().maxCoeff(), 0.0) << "stretched edge " << e;
    } else {
      ++compressed;
      EXPECT_LT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(dropped).eigenvalues().maxCoeff(), 1e-15)
          << "compressed edge " << e;
    }
  }
  EXPECT_GT(compressed, 0);
  EXPECT_LT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H - assembled(false)).eigenvalues().maxCoeff(), 1e-12);
}

// phi's derivatives, from which the solvers build their Hessians, against finite differences.
TEST(UnfoldingProblem, ChargeDerivativesMatchFiniteDifferences) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(1, 0.0, V, T);
  for (ChargeForm form : {ChargeForm::linear, ChargeForm::log}) {
    UnfoldingProblem p(V, T, 50, Eigen::MatrixXi(0, 2), form);
    for (double I : {0.3, 1.0, 4.5}) {
      const double h = 1e-5;
      const auto d = p.charge_derivatives(I), dp = p.charge_derivatives(I + h), dm = p.charge_derivatives(I - h);
      EXPECT_NEAR(d.d1, (dp.value - dm.value) / (2 * h), 1e-8);
      EXPECT_NEAR(d.d2, (dp.d1 - dm.d1) / (2 * h), 1e-8);
    }
  }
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

// Rest positions must have three columns: two read past each row (Vector3d of a 2-column row).
TEST(UnfoldingProblem, RejectsRestPositionsOfOtherWidths) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(1, 0.0, V, T);
  const Eigen::MatrixXd flat = V.leftCols(2);
  EXPECT_THROW(UnfoldingProblem(flat, T, 5000), unfold::Error);
}
