#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/newton_solver.hpp"

using unfold::energy::ChargeForm;

namespace {
// Relative growth of the x extent of a block of 3 x 3 x 3 cells stretched to aspect : 1 : 1 at its
// canonical pose (default alpha; nothing to unfold, so the charges can only stretch it).
double stretch_of_block(double aspect, ChargeForm form) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(3, 0.0, V, T);
  V.col(0) *= aspect;
  const unfold::energy::UnfoldingProblem p(V, T, unfold::energy::kDefaultAlpha, Eigen::MatrixXi(0, 2), form);
  const auto r = unfold::solve::solve_with_newton(p, unfold::solve::SolveOptions{});
  EXPECT_TRUE(r.converged) << r.status;
  const Eigen::MatrixXd W = p.positions(r.x);
  return (W.col(0).maxCoeff() - W.col(0).minCoeff()) / (V.col(0).maxCoeff() - V.col(0).minCoeff()) - 1.0;
}
}  // namespace

// Why the log charge exists: with the linear one the stretch that balances the charges grows with
// the square of the shape's length over its volume's cube root (a bar 3x longer stretches about
// 5x more); the log one normalizes the charges by the shape's own size (measured from aspect 3 to
// 9: linear 1.4 % -> 7.7 %, log 5.2 % -> 7.0 %).
TEST(ChargeForms, LogChargeStretchesThinShapesLikeThickOnes) {
  const double linear = stretch_of_block(9, ChargeForm::linear) / stretch_of_block(3, ChargeForm::linear);
  const double log = stretch_of_block(9, ChargeForm::log) / stretch_of_block(3, ChargeForm::log);
  EXPECT_GT(linear, 4.0);
  EXPECT_LT(log, 1.5);
}
