#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/alm_solver.hpp"

TEST(AlmSolver, MeritGradientMatchesFiniteDifferences) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(2, 0.3, V, T);
  unfold::energy::UnfoldingProblem p(V, T, 20);
  Eigen::VectorXd x = p.rest_dofs();
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.01 * std::cos(2.3 * i);
  // Keep the centroid at 0, where the translation-free gradient is the true one.
  Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>> m(x.data(), 3, x.size() / 3);
  m.colwise() -= m.rowwise().mean();
  Eigen::VectorXd lambda(p.num_vertices());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = 0.01 * std::sin(1.1 * i);
  const double rho = 3.0, mu = 1e-3;
  const auto [phi, g] = unfold::solve::detail::alm_merit(p, x, lambda, rho, mu);
  ASSERT_TRUE(std::isfinite(phi));
  const double h = 1e-6;
  Eigen::VectorXd fd(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    fd[i] = (unfold::solve::detail::alm_merit(p, xp, lambda, rho, mu).first -
             unfold::solve::detail::alm_merit(p, xm, lambda, rho, mu).first) / (2 * h);
  }
  Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>> f(fd.data(), 3, fd.size() / 3);
  f.colwise() -= f.rowwise().mean();
  EXPECT_LT((g - fd).cwiseAbs().maxCoeff(), 1e-6 * (1 + fd.cwiseAbs().maxCoeff()));
}
