// Tests of the built-in articulated example shape (src/unfold/example).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "unfold/example/articulated_shape.hpp"
#include "unfold/example/articulated_shape_detail.hpp"

namespace {

using unfold::example::articulated_shape;
using unfold::example::ArticulatedShapeOptions;

struct Mesh {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
};

Mesh make(int target, std::uint32_t seed, double bend = 0.7, double bump_height = 0.15) {
  ArticulatedShapeOptions o;
  o.target_vertices = target;
  o.pose_seed = seed;
  o.bend = bend;
  o.bump_height = bump_height;
  Mesh m;
  articulated_shape(o, m.V, m.F);
  return m;
}

// Directed edge counts; a closed, consistently oriented surface has every directed edge once
// and its reverse once.
::testing::AssertionResult closed_and_oriented(const Mesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = m.F(f, c), b = m.F(f, (c + 1) % 3);
      if (a == b) return ::testing::AssertionFailure() << "degenerate face " << f;
      if (a < 0 || a >= m.V.rows()) return ::testing::AssertionFailure() << "bad index in face " << f;
      ++directed[{a, b}];
    }
  for (const auto& [e, n] : directed) {
    if (n != 1) return ::testing::AssertionFailure() << "directed edge " << e.first << "-" << e.second << " used " << n << " times";
    if (!directed.count({e.second, e.first}))
      return ::testing::AssertionFailure() << "edge " << e.first << "-" << e.second << " is a border or misoriented";
  }
  return ::testing::AssertionSuccess();
}

// Every vertex is used and its faces form one fan (a single cycle of neighbours).
::testing::AssertionResult manifold_vertices(const Mesh& m) {
  std::vector<std::map<int, int>> next(static_cast<std::size_t>(m.V.rows()));  // around vertex v: b -> c for face (v,b,c)
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) next[static_cast<std::size_t>(m.F(f, c))][m.F(f, (c + 1) % 3)] = m.F(f, (c + 2) % 3);
  for (std::size_t v = 0; v < next.size(); ++v) {
    const auto& ring = next[v];
    if (ring.size() < 3) return ::testing::AssertionFailure() << "vertex " << v << " has " << ring.size() << " faces";
    int start = ring.begin()->first, cur = start;
    std::size_t steps = 0;
    do {
      auto it = ring.find(cur);
      if (it == ring.end()) return ::testing::AssertionFailure() << "open fan at vertex " << v;
      cur = it->second;
      ++steps;
    } while (cur != start && steps <= ring.size());
    if (steps != ring.size()) return ::testing::AssertionFailure() << "vertex " << v << " is non-manifold (several fans)";
  }
  return ::testing::AssertionSuccess();
}

double signed_volume(const Mesh& m) {
  double vol = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    vol += a.dot(b.cross(c)) / 6.0;
  }
  return vol;
}

double min_angle_deg(const Mesh& m) {
  double best = 180;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d a = m.V.row(m.F(f, c)), b = m.V.row(m.F(f, (c + 1) % 3)), d = m.V.row(m.F(f, (c + 2) % 3));
      const Eigen::Vector3d u = b - a, v = d - a;
      best = std::min(best, std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / M_PI);
    }
  return best;
}

bool self_intersects(const Mesh& m) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  CGAL::Surface_mesh<K::Point_3> sm;
  std::vector<CGAL::Surface_mesh<K::Point_3>::Vertex_index> vh;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) vh.push_back(sm.add_vertex(K::Point_3(m.V(i, 0), m.V(i, 1), m.V(i, 2))));
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    sm.add_face(vh[static_cast<std::size_t>(m.F(f, 0))], vh[static_cast<std::size_t>(m.F(f, 1))],
                vh[static_cast<std::size_t>(m.F(f, 2))]);
  return CGAL::Polygon_mesh_processing::does_self_intersect(sm);
}

int connected_components(const Mesh& m) {
  std::vector<int> parent(static_cast<std::size_t>(m.V.rows()));
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) parent[static_cast<std::size_t>(find(m.F(f, c)))] = find(m.F(f, (c + 1) % 3));
  std::set<int> roots;
  for (std::size_t i = 0; i < parent.size(); ++i) roots.insert(find(static_cast<int>(i)));
  return static_cast<int>(roots.size());
}

}  // namespace

TEST(ArticulatedShape, ClosedOrientedManifoldGenusZero) {
  for (std::uint32_t seed : {0u, 1u, 3u}) {
    SCOPED_TRACE(seed);
    const Mesh m = make(3000, seed);
    EXPECT_TRUE(closed_and_oriented(m));
    EXPECT_TRUE(manifold_vertices(m));
    EXPECT_EQ(connected_components(m), 1);
    EXPECT_EQ(m.V.rows() - m.F.rows() * 3 / 2 + m.F.rows(), 2) << "Euler characteristic of a sphere";
    EXPECT_GT(signed_volume(m), 0.0) << "outward orientation encloses a positive volume";
  }
}

TEST(ArticulatedShape, BodyLengthAboutOne) {
  const Mesh m = make(3000, 0);
  const Eigen::RowVector3d extent = m.V.colwise().maxCoeff() - m.V.colwise().minCoeff();
  EXPECT_NEAR(extent.maxCoeff(), 1.0, 0.1);
  EXPECT_NEAR(extent.y(), 1.0, 0.1) << "height (y up)";
  EXPECT_GT(signed_volume(m), 0.005);
}

TEST(ArticulatedShape, NoSelfIntersections) {
  for (int target : {1000, 3000}) {
    for (std::uint32_t seed : {0u, 1u, 2u, 3u, 4u}) {
      SCOPED_TRACE(::testing::Message() << "target " << target << " seed " << seed);
      EXPECT_FALSE(self_intersects(make(target, seed)));
      EXPECT_FALSE(self_intersects(make(target, seed, 1.0))) << "fully bent";
    }
  }
}

TEST(ArticulatedShape, VertexCountNearTarget) {
  for (int target : {500, 1000, 3000, 10000, 30000}) {
    const Mesh m = make(target, 1);
    EXPECT_NEAR(static_cast<double>(m.V.rows()) / target, 1.0, 0.15) << "target " << target << ": " << m.V.rows();
    EXPECT_EQ(m.F.rows(), 2 * m.V.rows() - 4) << "closed genus-0 triangle mesh";
    if (target == 30000) EXPECT_TRUE(closed_and_oriented(m));
  }
}

TEST(ArticulatedShape, SameConnectivityAcrossPosesAndBumps) {
  const Mesh rest = make(3000, 0);
  for (const Mesh& m : {make(3000, 1), make(3000, 3, 1.0), make(3000, 7, 0.3), make(3000, 2, 0.7, 0.0), make(3050, 5)}) {
    ASSERT_EQ(m.V.rows(), rest.V.rows());
    ASSERT_EQ(m.F.rows(), rest.F.rows());
    EXPECT_TRUE(m.F == rest.F);
  }
}

TEST(ArticulatedShape, PosesDifferAndBodyStays) {
  const Mesh a = make(3000, 0), b = make(3000, 3);
  const Eigen::VectorXd moved = (a.V - b.V).rowwise().norm();
  EXPECT_GT(moved.maxCoeff(), 0.1) << "limbs move between pose 0 and pose 3";
  // The torso, neck and head do not move; limb vertices move.
  const std::vector<int> part = unfold::example::detail::articulated_shape_part_labels(ArticulatedShapeOptions{});
  ASSERT_EQ(static_cast<Eigen::Index>(part.size()), a.V.rows());
  std::vector<int> per_part(5, 0);
  double body_moved = 0;
  for (std::size_t i = 0; i < part.size(); ++i) {
    ASSERT_GE(part[i], -1);
    ASSERT_LE(part[i], 3);
    ++per_part[static_cast<std::size_t>(part[i] + 1)];
    if (part[i] < 0) body_moved = std::max(body_moved, moved(static_cast<Eigen::Index>(i)));
  }
  EXPECT_EQ(body_moved, 0.0);
  for (int count : per_part) EXPECT_GT(count, 100);
  // Different seeds give different poses; bend 0 and seed 0 give the rest pose.
  EXPECT_GT((make(3000, 4).V - b.V).rowwise().norm().maxCoeff(), 0.05);
  EXPECT_TRUE(make(3000, 3, 0.0).V == a.V);
}

TEST(ArticulatedShape, Deterministic) {
  const Mesh a = make(3000, 3);
  unfold::example::detail::clear_articulated_shape_cache();
  const Mesh b = make(3000, 3);
  EXPECT_TRUE(a.F == b.F);
  EXPECT_TRUE(a.V == b.V) << "bit-identical after rebuilding from scratch";
  EXPECT_TRUE(make(3000, 3).V == a.V);
}

TEST(ArticulatedShape, WellShapedTriangles) {
  for (int target : {500, 1000, 3000, 10000}) {
    SCOPED_TRACE(target);
    EXPECT_GT(min_angle_deg(make(target, 0)), 25.0) << "rest pose";
    for (std::uint32_t seed : {1u, 2u, 3u}) {
      EXPECT_GT(min_angle_deg(make(target, seed)), 15.0) << "seed " << seed;
      EXPECT_GT(min_angle_deg(make(target, seed, 1.0)), 12.0) << "seed " << seed << " fully bent";
    }
  }
}

TEST(ArticulatedShape, BumpsRideAlongWithTheSkin) {
  // Posing is a rigid motion per vertex (determined by its rest position), so the bump offset of
  // every vertex keeps its length in every pose.
  EXPECT_GE(unfold::example::detail::articulated_shape_bump_count(), 24);
  const Mesh smooth0 = make(3000, 0, 0.7, 0.0), bumpy0 = make(3000, 0, 0.7, 0.15);
  const Mesh smooth3 = make(3000, 3, 0.7, 0.0), bumpy3 = make(3000, 3, 0.7, 0.15);
  const Eigen::VectorXd d0 = (bumpy0.V - smooth0.V).rowwise().norm();
  const Eigen::VectorXd d3 = (bumpy3.V - smooth3.V).rowwise().norm();
  EXPECT_LT((d0 - d3).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(d0.maxCoeff(), 0.002) << "bumps are visible";
  EXPECT_LT(d0.maxCoeff(), 0.02) << "bumps are small";
  const double bumped_fraction = static_cast<double>((d0.array() > 1e-9).count()) / static_cast<double>(d0.size());
  EXPECT_GT(bumped_fraction, 0.05);
  EXPECT_LT(bumped_fraction, 0.6);
}

TEST(ArticulatedShape, LimbsKeepClearOfEachOtherAndTheBody) {
  // Vertices far apart in the rest pose (not across a limb-body junction) stay apart in every
  // pose: no part touches another one.
  const Mesh rest = make(3000, 0);
  const std::vector<int> part = unfold::example::detail::articulated_shape_part_labels(ArticulatedShapeOptions{});
  for (std::uint32_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    const Mesh m = make(3000, seed, 1.0);
    double closest = 1e9;
    std::int64_t pairs = 0;
    for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
      if (part[static_cast<std::size_t>(i)] < 0) continue;
      for (Eigen::Index j = 0; j < m.V.rows(); ++j) {
        if (part[static_cast<std::size_t>(j)] == part[static_cast<std::size_t>(i)]) continue;
        if ((rest.V.row(i) - rest.V.row(j)).squaredNorm() < 0.15 * 0.15) continue;
        closest = std::min(closest, (m.V.row(i) - m.V.row(j)).squaredNorm());
        ++pairs;
      }
    }
    // Most pairs of vertices on different parts are compared (else the bound says nothing).
    EXPECT_GT(pairs, m.V.rows() * m.V.rows() / 4) << "seed " << seed;
    EXPECT_GT(std::sqrt(closest), 0.025) << "seed " << seed;
  }
}
