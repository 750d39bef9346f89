// The shared graph helpers of src/unfold/common: disjoint sets and Dijkstra on an edge list.
#include <gtest/gtest.h>

#include <cmath>

#include "unfold/common/error.hpp"
#include "unfold/common/incidence.hpp"
#include "unfold/common/shortest_paths.hpp"
#include "unfold/common/union_find.hpp"

TEST(UnionFind, RootsAreTheLowestIndexOfTheirSet) {
  unfold::UnionFind sets(6);
  sets.unite(4, 2);
  sets.unite(5, 4);
  sets.unite(3, 1);
  EXPECT_EQ(sets.find(5), 2);
  EXPECT_EQ(sets.find(4), 2);
  EXPECT_EQ(sets.find(3), 1);
  EXPECT_EQ(sets.find(0), 0);
  sets.unite(5, 3);  // joins {2, 4, 5} and {1, 3}
  for (int v : {1, 2, 3, 4, 5}) EXPECT_EQ(sets.find(v), 1) << v;
  EXPECT_EQ(sets.find(0), 0);
}

TEST(ShortestPaths, DijkstraTakesTheShorterDetourAndLeavesOtherComponentsInfinite) {
  // 0 -1- 1 -1- 2, a direct edge 0-2 of length 3 (longer than the detour), 3 -2- 4 apart.
  Eigen::MatrixXi E(4, 2);
  E << 0, 1, 1, 2, 0, 2, 3, 4;
  const Eigen::VectorXd lengths = (Eigen::VectorXd(4) << 1.0, 1.0, 3.0, 2.0).finished();
  const unfold::Incidence edges_of = unfold::vertex_incidence(5, E);
  const Eigen::VectorXd d = unfold::shortest_path_distances(edges_of, E, lengths, 0);
  ASSERT_EQ(d.size(), 5);
  EXPECT_EQ(d[0], 0.0);
  EXPECT_EQ(d[1], 1.0);
  EXPECT_EQ(d[2], 2.0);
  EXPECT_TRUE(std::isinf(d[3]));
  EXPECT_TRUE(std::isinf(d[4]));
  const Eigen::VectorXd from4 = unfold::shortest_path_distances(edges_of, E, lengths, 4);
  EXPECT_EQ(from4[3], 2.0);
  EXPECT_TRUE(std::isinf(from4[0]));
  // A source that is no vertex is an error (it wrote d[source] out of bounds).
  EXPECT_THROW(unfold::shortest_path_distances(edges_of, E, lengths, 5), unfold::Error);
  EXPECT_THROW(unfold::shortest_path_distances(edges_of, E, lengths, -1), unfold::Error);
}

TEST(Incidence, UsedVerticesMarksReferencedVerticesAndSkipsIndicesOutOfRange) {
  Eigen::MatrixXi F(2, 3);
  F << 0, 2, 3,  //
      3, 2, 7;   // 7 is past n = 6 (a Steiner point), so it is skipped, not written out of bounds
  EXPECT_EQ(unfold::used_vertices(6, F), (std::vector<char>{1, 0, 1, 1, 0, 0}));
  // Far past the end (and negative): a write there would crash even without a sanitizer, where
  // index 7 of a 6-vector can land in the allocation's slack unnoticed.
  F(1, 2) = 1 << 30;
  F(0, 0) = -(1 << 30);
  EXPECT_EQ(unfold::used_vertices(6, F), (std::vector<char>{0, 0, 1, 1, 0, 0}));
  EXPECT_EQ(unfold::used_vertices(3, Eigen::MatrixXi(0, 3)), (std::vector<char>{0, 0, 0}));
}

// Two triangles sharing edge {1, 2}, plus a third on that edge (non-manifold) and a lone one.
TEST(Incidence, FaceEdgesCountTheFacesOfEachUndirectedEdge) {
  Eigen::MatrixXi F(4, 3);
  F << 0, 1, 2,  //
      2, 1, 3,   //
      1, 2, 4,   //
      5, 6, 7;
  const std::vector<unfold::FaceEdge> edges = unfold::face_edges(F);
  const std::vector<unfold::FaceEdge> expected = {{0, 1, 1}, {0, 2, 1}, {1, 2, 3}, {1, 3, 1}, {1, 4, 1},
                                                  {2, 3, 1}, {2, 4, 1}, {5, 6, 1}, {5, 7, 1}, {6, 7, 1}};
  EXPECT_EQ(edges, expected);
  EXPECT_EQ(unfold::faces_using_edge(edges, 2, 1), 3);
  EXPECT_EQ(unfold::faces_using_edge(edges, 1, 2), 3);
  EXPECT_EQ(unfold::faces_using_edge(edges, 3, 2), 1);
  EXPECT_EQ(unfold::faces_using_edge(edges, 0, 3), 0);
  EXPECT_EQ(unfold::faces_using_edge(edges, 7, 9), 0);
  EXPECT_TRUE(unfold::face_edges(Eigen::MatrixXi(0, 3)).empty());
}
