#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/geodesic/edge_graph_distance.hpp"
#include "unfold/metrics/surface_measures.hpp"

namespace {
void grid(int k, Eigen::MatrixXd& V, Eigen::MatrixXi& F) { unfold::testing::unit_square_grid(k, V, F); }
}  // namespace

TEST(EdgeGraphDistance, GridDistancesAreExactAlongAxes) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  grid(10, V, F);
  const Eigen::VectorXd d = unfold::geodesic::edge_graph_distances(V, F, 0);
  EXPECT_NEAR(d[10], 1.0, 1e-12);               // along the x axis
  EXPECT_NEAR(d[10 * 11 + 10], std::sqrt(2.0), 1e-12);  // along the diagonal edges
  EXPECT_NEAR(unfold::geodesic::edge_graph_diameter(V, F), std::sqrt(2.0), 1e-12);
}

TEST(EdgeGraphDistance, StretchOfScaledCopyIsTheScale) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  grid(6, V, F);
  EXPECT_NEAR(unfold::metrics::stretch_percent(V, 1.14 * V, F), 14.0, 1e-9);
  EXPECT_NEAR(unfold::metrics::surface_area(V, F), 1.0, 1e-12);
}

TEST(EdgeGraphDistance, BadFaceIndicesAreAnError) {
  Eigen::MatrixXd V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Eigen::MatrixXi F(1, 3);
  F << 0, 1, 7;
  EXPECT_THROW(unfold::geodesic::edge_graph_distances(V, F, 0), unfold::Error);
  EXPECT_THROW(unfold::geodesic::edge_graph_diameter(V, F), unfold::Error);
  F << 0, 1, -1;
  EXPECT_THROW(unfold::geodesic::edge_graph_distances(V, F, 0), unfold::Error);
}
