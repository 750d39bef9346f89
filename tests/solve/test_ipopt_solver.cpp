#include <gtest/gtest.h>

#include "solve/cube_unfolding_case.hpp"
#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/ipopt_solver.hpp"

using unfold::energy::ChargeForm;
using unfold::energy::UnfoldingProblem;
using unfold::solve::detail::ipopt_derivatives_dense;

namespace {
struct Fixture {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  Fixture() { unfold::testing::cube_tet_mesh(2, 0.3, V, T); }
};
// Ipopt's variables off the rest state: the dofs, and for the log charge its moment variable t.
Eigen::VectorXd perturbed(const UnfoldingProblem& p) {
  const Eigen::Index n = p.rest_dofs().size();
  const bool log = p.charge_form() == ChargeForm::log;
  Eigen::VectorXd x(n + log);
  x.head(n) = p.rest_dofs();
  for (Eigen::Index i = 0; i < n; ++i) x[i] += 0.02 * std::cos(2.3 * i);
  if (log) x[n] = 1.05 * x.head(n).squaredNorm() / p.num_vertices();
  return x;
}
// Centroid rows, one-ring rows, tet rows, and the log charge's moment row.
int constraint_count(const UnfoldingProblem& p) {
  return 3 + p.num_vertices() + p.num_tets() + (p.charge_form() == ChargeForm::log);
}
const ChargeForm kForms[] = {ChargeForm::linear, ChargeForm::log};
}  // namespace

TEST(IpoptSolver, ObjectiveGradientMatchesFiniteDifferences) {
  Fixture f;
  for (ChargeForm form : kForms) {
    UnfoldingProblem p(f.V, f.T, 20, Eigen::MatrixXi(0, 2), form);
    const Eigen::VectorXd x = perturbed(p);
    const int m = constraint_count(p);
    const auto d = ipopt_derivatives_dense(p, x, 1.0, Eigen::VectorXd::Zero(m));
    const Eigen::VectorXd fd = unfold::testing::central_difference_gradient(
        [&](const Eigen::VectorXd& y) { return ipopt_derivatives_dense(p, y, 1, Eigen::VectorXd::Zero(m)).objective; }, x);
    for (Eigen::Index i = 0; i < x.size(); ++i) EXPECT_NEAR(d.gradient[i], fd[i], 1e-6 * (1 + std::abs(fd[i])));
  }
}

TEST(IpoptSolver, ConstraintJacobianMatchesFiniteDifferences) {
  Fixture f;
  for (ChargeForm form : kForms) {
    UnfoldingProblem p(f.V, f.T, 20, Eigen::MatrixXi(0, 2), form);
    const Eigen::VectorXd x = perturbed(p);
    const int m = constraint_count(p);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m);
    const auto d = ipopt_derivatives_dense(p, x, 1.0, zero);
    const Eigen::MatrixXd fd = unfold::testing::central_difference_jacobian(
        [&](const Eigen::VectorXd& y) { return Eigen::VectorXd(ipopt_derivatives_dense(p, y, 1, zero).constraints); }, x);
    EXPECT_LT((d.jacobian - fd).cwiseAbs().maxCoeff(), 1e-6 * (1 + fd.cwiseAbs().maxCoeff()));
  }
}

TEST(IpoptSolver, LagrangianHessianMatchesFiniteDifferences) {
  Fixture f;
  for (ChargeForm form : kForms) {
    UnfoldingProblem p(f.V, f.T, 20, Eigen::MatrixXi(0, 2), form);
    const Eigen::VectorXd x = perturbed(p);
    const int m = constraint_count(p);
    Eigen::VectorXd lambda(m);
    for (int c = 0; c < m; ++c) lambda[c] = 0.3 * std::sin(0.7 * c + 0.1);
    const double sigma = 0.8;
    const auto d = ipopt_derivatives_dense(p, x, sigma, lambda);
    // Gradient of the Lagrangian sigma * grad E + J^T lambda, differentiated numerically.
    auto lagrangian_gradient = [&](const Eigen::VectorXd& y) {
      const auto dy = ipopt_derivatives_dense(p, y, 1.0, lambda);
      return Eigen::VectorXd(sigma * dy.gradient + dy.jacobian.transpose() * lambda);
    };
    const Eigen::MatrixXd fd = unfold::testing::central_difference_jacobian(lagrangian_gradient, x);
    EXPECT_LT((d.hessian - fd).cwiseAbs().maxCoeff(), 1e-5 * (1 + fd.cwiseAbs().maxCoeff()));
  }
}

TEST(IpoptSolver, RefusesTermsItIsNotGiven) {
  // Ipopt sees Eq. 4 only: with a pose guide it would minimize another energy than energy().
  Fixture f;
  UnfoldingProblem p(f.V, f.T);
  std::vector<int> all(p.num_vertices());
  for (int i = 0; i < p.num_vertices(); ++i) all[i] = i;
  p.set_pose_guide(unfold::energy::PoseGuide(p.num_vertices(), all, f.V, 1.0));
  EXPECT_THROW(unfold::solve::solve_with_ipopt(p), unfold::Error);
  // Nor the region charge (canonical_pose refuses both before; this is the solver's own guard).
  UnfoldingProblem q(f.V, f.T);
  unfold::energy::RegionChargeOptions region;
  region.weight = 1;
  q.set_region_charge(region);
  EXPECT_THROW(unfold::solve::solve_with_ipopt(q), unfold::Error);
}

TEST(IpoptSolver, UnfoldsACubeKeepingVolumesAndCentroid) {
  for (ChargeForm form : kForms)
    unfold::testing::expect_cube_unfolds(unfold::solve::solve_with_ipopt, 1e-6, 1e-6, form);
}
