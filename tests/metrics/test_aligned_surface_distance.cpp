// The resolution-robustness measure: ~0 for two meshings of one surface in any rigid placement,
// clearly larger for a different surface; area sampling is uniform.
#include <gtest/gtest.h>

#include "align/align_test_shapes.hpp"
#include "unfold/mesh/simplify_surface.hpp"
#include "unfold/metrics/aligned_surface_distance.hpp"
#include "unfold/metrics/surface_sampling.hpp"

namespace {

namespace shapes = unfold::testing::align;

TEST(AreaSamples, UniformOnTheUnitSquare) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::unit_square_grid(4, V, F);
  const Eigen::MatrixXd P = unfold::metrics::area_samples(V, F, 20000, 5);
  // Mean (1/2, 1/2, 0) and variance 1/12 per axis, within 5 standard errors.
  EXPECT_NEAR(P.col(0).mean(), 0.5, 5 * std::sqrt(1.0 / 12 / 20000));
  EXPECT_NEAR(P.col(1).mean(), 0.5, 5 * std::sqrt(1.0 / 12 / 20000));
  EXPECT_NEAR((P.col(0).array() - 0.5).square().mean(), 1.0 / 12, 0.003);
  EXPECT_EQ(P.col(2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(P, unfold::metrics::area_samples(V, F, 20000, 5));
}

TEST(AlignedSurfaceDistance, TwoMeshingsOfOneSurfaceAreClose) {
  Eigen::MatrixXd V, W;
  Eigen::MatrixXi F, G;
  shapes::bumpy_ellipsoid(4, V, F);
  unfold::mesh::simplify_surface(V, F, 400, W, G);
  std::mt19937 rng(2);
  const Eigen::Matrix3d R = shapes::random_rotation(rng);
  const Eigen::MatrixXd W_moved = ((W * R.transpose()).rowwise() + Eigen::RowVector3d(3, 1, -2)).eval();
  const double same = unfold::metrics::aligned_surface_distance(V, F, W_moved, G);
  Eigen::MatrixXd S;
  Eigen::MatrixXi FS;
  shapes::icosphere(4, S, FS);
  S *= 2.0;
  const double different = unfold::metrics::aligned_surface_distance(V, F, S, FS);
  // 400 vertices on a surface of area ~55: the simplified surface deviates by a few thousandths.
  EXPECT_LT(same, 0.003);
  EXPECT_GT(different, 10 * same);
}

}  // namespace
