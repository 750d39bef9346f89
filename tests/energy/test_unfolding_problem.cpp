#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/tet_volume.hpp"
#include "unfold/energy/unfolding_problem.hpp"

using unfold::energy::ChargeForm;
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
