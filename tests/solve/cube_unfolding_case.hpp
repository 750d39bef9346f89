#pragma once
// The cube case every solver of the unfolding problem must pass: the same problem, the checks of
// its result (Eqs. 5 and 6 hold, the centroid stays fixed, the charge spreads the vertices).
#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/solve/solve_options.hpp"

namespace unfold::testing {

template <class Solve>
void expect_cube_unfolds(Solve solve, double volume_tolerance, double centroid_tolerance,
                         energy::ChargeForm charge = energy::ChargeForm::linear) {
  SCOPED_TRACE(energy::charge_form_name(charge));
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  cube_tet_mesh(3, 0.2, V, T);
  const energy::UnfoldingProblem p(V, T, 50, Eigen::MatrixXi(0, 2), charge);
  solve::SolveOptions o;
  o.max_iterations = 500;
  const solve::SolveResult r = solve(p, o);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_LT(r.energy_final, r.energy_initial);
  const auto c = p.check_constraints(r.x);
  EXPECT_LT(c.max_relative_volume_error, volume_tolerance);
  EXPECT_EQ(c.inverted_tets, 0);
  EXPECT_GE(c.min_tet_volume_over_eps, 1.0 - 1e-6);
  EXPECT_LT(c.centroid_offset, centroid_tolerance);
  // The charge term pushes vertices apart: the spread grows.
  EXPECT_GT(r.x.squaredNorm(), p.rest_dofs().squaredNorm() * 1.0001);
}

}  // namespace unfold::testing
