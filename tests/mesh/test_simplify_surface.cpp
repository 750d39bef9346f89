// Edge-collapse simplification: reaches the target, keeps the shape, gives a clean surface from
// a clean one, copes with non-manifold soups.
#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/io/surface_check.hpp"
#include "unfold/mesh/simplify_surface.hpp"

namespace {

using unfold::mesh::simplify_surface;

TEST(SimplifySurface, SphereKeepsItsShapeAndTopology) {
  Eigen::MatrixXd V, W;
  Eigen::MatrixXi F, G;
  unfold::testing::unit_icosphere(4, V, F);  // 2562 vertices
  const auto stats = simplify_surface(V, F, 500, W, G);
  EXPECT_EQ(stats.input_vertices, 2562);
  EXPECT_EQ(stats.output_vertices, W.rows());
  // The collapses stop below 3 * 500 edges (1497 on a closed genus-0 surface, V = E / 3 + 2):
  // 501 vertices, the rule simplify's help states.
  EXPECT_EQ(W.rows(), 501);
  EXPECT_TRUE(unfold::io::check_surface(W, G).clean()) << unfold::io::check_surface(W, G).describe();
  // Vertices stay on the sphere (placements are optimal for the quadrics of its faces).
  const Eigen::VectorXd r = W.rowwise().norm();
  EXPECT_GT(r.minCoeff(), 0.97);
  EXPECT_LT(r.maxCoeff(), 1.01);
}

// With one handle the same rule leaves N - 1 vertices (V = E / 3 on a torus).
TEST(SimplifySurface, TorusEndsTwoBelowTheSphere) {
  Eigen::MatrixXd V, W;
  Eigen::MatrixXi F, G;
  unfold::testing::torus(1.0, 0.35, 64, 32, V, F);  // 2048 vertices
  simplify_surface(V, F, 400, W, G);
  EXPECT_EQ(W.rows(), 399);
  EXPECT_TRUE(unfold::io::check_surface(W, G).clean()) << unfold::io::check_surface(W, G).describe();
}

TEST(SimplifySurface, SmallInputIsReturnedUnchanged) {
  Eigen::MatrixXd V, W;
  Eigen::MatrixXi F, G;
  unfold::testing::unit_icosphere(1, V, F);
  const auto stats = simplify_surface(V, F, 500, W, G);
  EXPECT_EQ(stats.collapsed_edges, 0);
  EXPECT_EQ(W, V);
  EXPECT_EQ(G, F);
}

TEST(SimplifySurface, NonManifoldSoupBecomesValid) {
  // Two spheres touching at one shared vertex (a non-manifold vertex), plus a duplicate face.
  Eigen::MatrixXd A;
  Eigen::MatrixXi FA;
  unfold::testing::unit_icosphere(3, A, FA);
  const Eigen::RowVector3d top = A.row(0);
  Eigen::MatrixXd V(2 * A.rows() - 1, 3);
  V.topRows(A.rows()) = A;
  Eigen::VectorXi map(A.rows());
  map(0) = 0;
  for (Eigen::Index i = 1, k = A.rows(); i < A.rows(); ++i, ++k) {
    V.row(k) = 2 * top - A.row(i);  // mirrored through the shared vertex
    map(i) = static_cast<int>(k);
  }
  Eigen::MatrixXi F(2 * FA.rows() + 1, 3);
  F.topRows(FA.rows()) = FA;
  for (Eigen::Index f = 0; f < FA.rows(); ++f) F.row(FA.rows() + f) << map(FA(f, 0)), map(FA(f, 2)), map(FA(f, 1));
  F.row(F.rows() - 1) = FA.row(0);
  Eigen::MatrixXd W;
  Eigen::MatrixXi G;
  simplify_surface(V, F, 300, W, G);
  const auto d = unfold::io::check_surface(W, G);
  EXPECT_EQ(d.non_manifold_vertices, 0) << d.describe();
  EXPECT_EQ(d.non_manifold_edges, 0) << d.describe();
  EXPECT_EQ(d.boundary_edges, 0) << d.describe();
  EXPECT_LE(W.rows(), 320);
}

TEST(SimplifySurface, RejectsBadInput) {
  Eigen::MatrixXd V, W;
  Eigen::MatrixXi F, G;
  unfold::testing::unit_icosphere(2, V, F);
  EXPECT_THROW(simplify_surface(V, F, 3, W, G), unfold::Error);
  F(0, 0) = 100000;
  EXPECT_THROW(simplify_surface(V, F, 50, W, G), unfold::Error);
}

}  // namespace
