#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "solve/cube_unfolding_case.hpp"
#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/mesh/simplify_surface.hpp"
#include "unfold/solve/canonical_pose.hpp"
#include "unfold/solve/ipopt_solver.hpp"
#include "unfold/solve/newton_solver.hpp"
#include "unfold/solve/symmetric_indefinite_solver.hpp"

using unfold::energy::UnfoldingProblem;

TEST(SymmetricIndefiniteSolver, SolvesAQuasiDefiniteSystemAndCountsItsNegativeEigenvalues) {
  // [H J^T; J -d] with H = tridiag(-1, 4, -1) (3 x 3) and one constraint row: one negative eigenvalue.
  const std::vector<int> rows = {0, 1, 1, 2, 2, 3, 3, 3, 3};
  const std::vector<int> cols = {0, 0, 1, 1, 2, 0, 1, 2, 3};
  const std::vector<double> values = {4, -1, 4, -1, 4, 1, 2, 3, -1e-8};
  unfold::solve::SymmetricIndefiniteSolver solver(4, rows, cols);
  ASSERT_TRUE(solver.factorize(values));
  EXPECT_EQ(solver.negative_eigenvalues(), 1);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(4, 4);
  for (size_t s = 0; s < rows.size(); ++s) K(rows[s], cols[s]) = K(cols[s], rows[s]) = values[s];
  const Eigen::Vector4d b(1, -2, 3, 0.5);
  EXPECT_LT((K * solver.solve(b) - b).norm(), 1e-10);
  Eigen::MatrixXd B(4, 3);
  B << 1, 0, 2, -2, 1, 0, 3, 0, -1, 0.5, 1, 4;
  const Eigen::MatrixXd X = solver.solve_columns(B);  // all columns in one pass
  ASSERT_EQ(X.cols(), 3);
  EXPECT_LT((K * X - B).norm(), 1e-10);
  EXPECT_LT((X.col(0) - solver.solve(b)).norm(), 1e-12);
}

TEST(SymmetricIndefiniteSolver, SameMatrixSameSolutionBitForBit) {
  // The 7-point Laplacian of a 16^3 grid plus 1 on the diagonal, factorized by two solvers
  // analysed separately: the fill-reducing ordering must not vary between analyses (SCOTCH's did,
  // so the same input gave other Newton iterates), and must be one of the two asked for.
  const int m = 16, n = m * m * m;
  std::vector<int> rows, cols;
  std::vector<double> values;
  auto id = [&](int i, int j, int k) { return (i * m + j) * m + k; };
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) {
        const int v = id(i, j, k);
        rows.push_back(v), cols.push_back(v), values.push_back(7.0);
        if (i > 0) rows.push_back(v), cols.push_back(id(i - 1, j, k)), values.push_back(-1.0);
        if (j > 0) rows.push_back(v), cols.push_back(id(i, j - 1, k)), values.push_back(-1.0);
        if (k > 0) rows.push_back(v), cols.push_back(id(i, j, k - 1)), values.push_back(-1.0);
      }
  Eigen::VectorXd b(n);
  for (int v = 0; v < n; ++v) b[v] = std::sin(0.37 * v);
  Eigen::VectorXd first;
  for (int run = 0; run < 2; ++run) {
    unfold::solve::SymmetricIndefiniteSolver solver(n, rows, cols);
    EXPECT_TRUE(solver.ordering() == "QAMD" || solver.ordering() == "METIS") << solver.ordering();
    ASSERT_TRUE(solver.factorize(values));
    EXPECT_EQ(solver.negative_eigenvalues(), 0);
    const Eigen::VectorXd x = solver.solve(b);
    if (run == 0) first = x;
    else EXPECT_EQ((x - first).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(SymmetricIndefiniteSolver, DiagonalMatrixInBlocksOfFour) {
  // No off-diagonal block: nothing for METIS to dissect, so QAMD orders it.
  const std::vector<int> rows = {0, 1, 2, 3, 4, 5, 6, 7}, cols = rows;
  const std::vector<double> values = {2, -1, 4, 5, 1, 3, -2, 8};
  unfold::solve::SymmetricIndefiniteSolver solver(8, rows, cols, 4);
  EXPECT_EQ(solver.ordering(), "QAMD");
  ASSERT_TRUE(solver.factorize(values));
  EXPECT_EQ(solver.negative_eigenvalues(), 2);
  const Eigen::VectorXd x = solver.solve(Eigen::VectorXd::Ones(8));
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(x[i], 1.0 / values[i], 1e-14);
  EXPECT_THROW(std::make_unique<unfold::solve::SymmetricIndefiniteSolver>(8, rows, cols, 3), unfold::Error);
}

TEST(NewtonSolver, UnfoldsACubeKeepingVolumesAndCentroid) {
  for (auto form : {unfold::energy::ChargeForm::linear, unfold::energy::ChargeForm::log})
    unfold::testing::expect_cube_unfolds(unfold::solve::solve_with_newton, 1e-6, 1e-12, form);
}

// With `variant` applied to the options after `base`, the solve reaches the energy of the solve
// with `base` alone (issue 9's quality bar: no higher than the reference's plus 0.1 % of its
// magnitude) with the constraints met, on an articulated shape of about `vertices` vertices,
// with either charge form. The variant must change the solve's path (an option that never reached
// the solver would give the same deterministic iterates, bit for bit, and pass the rest).
template <class Base, class Variant>
void expect_same_solution(int vertices, Base base, Variant variant) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::articulated_example(vertices, 4, V, F);
  for (auto form : {unfold::energy::ChargeForm::linear, unfold::energy::ChargeForm::log}) {
    SCOPED_TRACE(unfold::energy::charge_form_name(form));
    unfold::solve::CanonicalPoseOptions options;
    options.charge = form;
    base(options);
    const auto reference = unfold::solve::canonical_pose(V, F, options);
    variant(options);
    const auto changed = unfold::solve::canonical_pose(V, F, options);
    ASSERT_TRUE(reference.solve.converged) << reference.solve.status;
    ASSERT_TRUE(changed.solve.converged) << changed.solve.status;
    ASSERT_EQ(changed.V.rows(), reference.V.rows());
    EXPECT_GT((changed.V - reference.V).cwiseAbs().maxCoeff(), 0.0) << "the variant changed nothing";
    EXPECT_LE(changed.solve.energy_final, reference.solve.energy_final + 1e-3 * std::abs(reference.solve.energy_final));
    EXPECT_LE(changed.max_relative_volume_error, 1e-6);
    EXPECT_EQ(changed.inverted_tets, 0);
    EXPECT_GE(changed.min_tet_volume_over_eps, 1.0 - 1e-6);
  }
}

// Same problem, same stopping rule: the Newton solver reaches the interior-point reference's
// energy on an articulated shape.
TEST(NewtonSolver, ReachesTheInteriorPointReferenceEnergyOnAnArticulatedShape) {
  expect_same_solution(
      700, [](auto& o) { o.solver = "ipopt"; }, [](auto& o) { o.solver = "newton"; });
}

// Spectacles fold at two hinges whose swing costs almost no spring energy: the Newton step along
// them is huge, and with the smallest inertia-correcting shift the line search cut every step to
// alpha = 2^-9 (McGill b181 at 1500 vertices: not converged after 400 iterations). The short-step
// shift (NewtonSolver, kShortStep) converges in about 165.
TEST(NewtonSolver, ConvergesOnSpectaclesWithNearlyFlatHinges) {
  const std::string dir = unfold::testing::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "shared data absent";
  const auto mesh = unfold::io::read_surface(std::filesystem::path(dir) / "mcgill_articulated" / "b181.obj.xz");
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::mesh::simplify_surface(mesh.V, mesh.F, 1500, V, F);
  unfold::solve::CanonicalPoseOptions options;
  options.solver = "newton";
  options.solve.max_iterations = 400;
  const auto r = unfold::solve::canonical_pose(V, F, options);
  EXPECT_TRUE(r.solve.converged) << r.solve.status << " after " << r.solve.iterations << " iterations";
  EXPECT_LE(r.max_relative_volume_error, 1e-6);
  EXPECT_EQ(r.inverted_tets, 0);
}

// The convexified first stage (SolveOptions::convex_first_stage) changes the path, not the problem.
TEST(NewtonSolver, ConvexFirstStageReachesTheSameEnergy) {
  expect_same_solution(
      900, [](auto&) {}, [](auto& o) { o.solve.convex_first_stage = true; });
}

// So does the projected fallback (SolveOptions::projected_fallback), on the paper's tet meshes (TetGen
// -pY, with slivers whose barrier curvature makes the exact matrix need large shifts near the
// rest state). On this small shape both paths take about 33 factorizations; what it saves on
// SCAPE mesh000 is in the README's solver table.
TEST(NewtonSolver, ProjectedFallbackReachesTheSameEnergy) {
  expect_same_solution(
      1500,
      [](auto& o) {
        o.tet.quality = 0;
        o.solve.projected_fallback = false;
      },
      [](auto& o) { o.solve.projected_fallback = true; });
}
