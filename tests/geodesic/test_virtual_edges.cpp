// Topological noise: random vertex pairs, geodesic shortcuts along virtual edges, and the extra
// springs of the unfolding energy.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/geodesic/virtual_edges.hpp"

namespace {

using unfold::geodesic::random_vertex_pairs;
using unfold::geodesic::short_circuited;

TEST(VirtualEdges, RandomPairsAreDistinctSeededAndInRange) {
  const Eigen::MatrixXi E = random_vertex_pairs(50, 10, 3);
  ASSERT_EQ(E.rows(), 10);
  std::set<std::pair<int, int>> pairs;
  for (int e = 0; e < 10; ++e) {
    EXPECT_NE(E(e, 0), E(e, 1));
    EXPECT_GE(E.minCoeff(), 0);
    EXPECT_LT(E.maxCoeff(), 50);
    pairs.insert({std::min(E(e, 0), E(e, 1)), std::max(E(e, 0), E(e, 1))});
  }
  EXPECT_EQ(pairs.size(), 10u);
  EXPECT_EQ(E, random_vertex_pairs(50, 10, 3));
  EXPECT_NE(E, random_vertex_pairs(50, 10, 4));
  EXPECT_THROW(random_vertex_pairs(3, 4, 1), unfold::Error);
}

TEST(VirtualEdges, ShortcutsOnACircleAreExactShortestPaths) {
  // n points on the unit circle with arc-length geodesics; two chords as virtual edges.
  const int n = 64;
  Eigen::MatrixXd V(n, 3);
  for (int i = 0; i < n; ++i) V.row(i) << std::cos(2 * std::numbers::pi * i / n), std::sin(2 * std::numbers::pi * i / n), 0;
  auto arc = [&](int i, int j) {
    const int k = std::abs(i - j) % n;
    return 2 * std::numbers::pi * std::min(k, n - k) / n;
  };
  auto base = [&](int s) {
    Eigen::VectorXd d(n);
    for (int v = 0; v < n; ++v) d[v] = arc(s, v);
    return d;
  };
  Eigen::MatrixXi E(2, 2);
  E << 0, 32, 16, 48;  // two diameters (chord 2 instead of arc pi)
  const auto d = short_circuited(base, V, E);
  // Brute force: Floyd-Warshall on the complete graph of arc distances plus the chords.
  Eigen::MatrixXd G(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = arc(i, j);
  for (int e = 0; e < 2; ++e) G(E(e, 0), E(e, 1)) = G(E(e, 1), E(e, 0)) = 2.0;
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) G(i, j) = std::min(G(i, j), G(i, k) + G(k, j));
  for (int s : {0, 5, 20, 40}) {
    const Eigen::VectorXd ds = d(s);
    for (int v = 0; v < n; ++v) EXPECT_NEAR(ds[v], G(s, v), 1e-12) << s << " " << v;
  }
  EXPECT_NEAR(d(0)[32], 2.0, 1e-12);
  // No virtual edges: the base function itself.
  EXPECT_EQ(short_circuited(base, V, Eigen::MatrixXi(0, 2))(3), base(3));
}

TEST(VirtualEdges, AreExtraSpringsOfTheUnfoldingEnergy) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(3, 0.0, V, T);
  const unfold::energy::UnfoldingProblem plain(V, T);
  Eigen::MatrixXi E(3, 2);
  E << 0, static_cast<int>(V.rows()) - 1,  // opposite corners: a new spring
      0, 0,                                 // a vertex to itself: skipped
      static_cast<int>(V.rows()) - 1, 0;    // the same pair again: skipped
  const unfold::energy::UnfoldingProblem noisy(V, T, unfold::energy::kDefaultAlpha, E);
  EXPECT_EQ(noisy.num_virtual_edges(), 1);
  ASSERT_EQ(noisy.num_edges(), plain.num_edges() + 1);
  const int e = plain.num_edges();
  EXPECT_EQ(noisy.edges()(e, 0), 0);
  EXPECT_EQ(noisy.edges()(e, 1), V.rows() - 1);
  const Eigen::VectorXd& x0 = noisy.rest_dofs();
  EXPECT_NEAR(noisy.edge_rest_lengths()[e], (x0.segment<3>(0) - x0.segment<3>(3 * (V.rows() - 1))).norm(), 1e-12);
  // Stretching the spring costs energy that the plain problem does not see.
  Eigen::VectorXd x = noisy.rest_dofs();
  x.segment<3>(0) *= 1.3;
  EXPECT_GT(noisy.spring_energy(x) - noisy.spring_energy(noisy.rest_dofs()),
            plain.spring_energy(x) - plain.spring_energy(plain.rest_dofs()));
}

// Two vertices at the same rest position (a tet on a coincident copy of vertex 0): a spring
// between them had infinite weight, and the energy at rest was NaN. It is skipped.
TEST(VirtualEdges, APairAtOnePositionIsSkipped) {
  Eigen::MatrixXd V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0;  // vertex 4 = vertex 0
  Eigen::MatrixXi T(2, 4);
  T << 0, 1, 2, 3, 4, 1, 2, 3;
  Eigen::MatrixXi E(2, 2);
  E << 0, 4,  // zero rest length: skipped
      4, 0;   // the same pair again
  const unfold::energy::UnfoldingProblem noisy(V, T, unfold::energy::kDefaultAlpha, E);
  EXPECT_EQ(noisy.num_virtual_edges(), 0);
  EXPECT_TRUE(std::isfinite(noisy.energy(noisy.rest_dofs())));
  EXPECT_TRUE(noisy.edge_weights().allFinite());
}

}  // namespace
