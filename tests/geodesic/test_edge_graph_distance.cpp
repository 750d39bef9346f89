#include <gtest/gtest.h>

#include "unfold/geodesic/edge_graph_distance.hpp"
#include "unfold/metrics/surface_measures.hpp"

namespace {
// A flat grid of (k+1)^2 vertices on the unit square.
void grid(int k, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  V.resize((k + 1) * (k + 1), 3);
  F.resize(2 * k * k, 3);
  for (int y = 0; y <= k; ++y)
    for (int x = 0; x <= k; ++x) V.row(y * (k + 1) + x) << double(x) / k, double(y) / k, 0;
  int f = 0;
  for (int y = 0; y < k; ++y)
    for (int x = 0; x < k; ++x) {
      const int a = y * (k + 1) + x, b = a + 1, c = a + k + 1, d = c + 1;
      F.row(f++) << a, b, d;
      F.row(f++) << a, d, c;
    }
}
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
