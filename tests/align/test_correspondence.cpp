#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <numeric>
#include <random>
#include <set>

#include "align_test_shapes.hpp"
#include "unfold/align/align_rigidly.hpp"
#include "unfold/align/correspondence.hpp"
#include "unfold/common/error.hpp"
#include "unfold/geodesic/edge_graph_distance.hpp"
#include "unfold/metrics/correspondence_measures.hpp"

namespace ua = unfold::align;
namespace um = unfold::metrics;
using unfold::testing::align::bumpy_ellipsoid;
using unfold::testing::align::moved;
using unfold::testing::align::random_rotation;
using unfold::testing::align::Shape;
using unfold::testing::align::test_shape;

namespace {
unfold::SourceDistances geodesics(const Shape& s) {
  return [&s](int v) { return unfold::geodesic::edge_graph_distances(s.V, s.F, v); };
}
Eigen::VectorXi identity(Eigen::Index n) { return Eigen::VectorXi::LinSpaced(n, 0, static_cast<int>(n) - 1); }
}  // namespace

TEST(CorrespondClosestPoints, ShapeWithItselfIsTheIdentity) {
  const Shape& s = test_shape();
  EXPECT_EQ(ua::correspond_closest_points(s.V, s.V), identity(s.V.rows()));
  // Also after aligning a rigidly moved copy back.
  std::mt19937 rng(11);
  const Eigen::MatrixXd W = moved(s.V, random_rotation(rng), Eigen::RowVector3d(3, 1, -2));
  const ua::RigidAlignmentResult r = ua::align_rigidly(W, s.F, s.V, s.F);
  const ua::ClosestPoints tree(s.V);
  EXPECT_EQ(ua::correspond_closest_points(r.transform.apply(W), tree), identity(s.V.rows()));
}

TEST(CorrespondMeasures, DistortionIsZeroForTheIdentityAndPositiveForAShuffle) {
  const Shape& s = test_shape();
  const Eigen::Index n = s.V.rows();
  const Eigen::VectorXi id = identity(n);
  std::atomic<int> calls{0};
  auto counting = [&](int v) {
    ++calls;
    return unfold::geodesic::edge_graph_distances(s.V, s.F, v);
  };
  um::DistortionOptions all;
  all.max_sources = 0;
  const um::Distortion zero = um::ground_truth_distortion(id, id, counting, all);
  EXPECT_EQ(zero.value, 0.0);
  EXPECT_EQ(zero.evaluated_sources, n);
  EXPECT_EQ(zero.geodesic_queries, calls.load());
  EXPECT_LE(zero.geodesic_queries, n + all.diameter_sweeps);
  // Sweeps give a lower bound of the diameter; with every vertex queried the estimate is the
  // largest distance of all the fields, i.e. exact, and at least the sweep value.
  EXPECT_GE(zero.diameter, unfold::geodesic::edge_graph_diameter(s.V, s.F) - 1e-12);

  std::vector<int> perm(static_cast<size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  std::mt19937 rng(12);
  std::shuffle(perm.begin(), perm.end(), rng);
  const Eigen::VectorXi shuffled = Eigen::Map<Eigen::VectorXi>(perm.data(), n);
  const um::Distortion d = um::ground_truth_distortion(shuffled, id, geodesics(s), all);
  EXPECT_GT(d.value, 0.2);  // a random map is far off: about a third of the diameter on average
  EXPECT_LT(d.value, 1.0);

  // Sampled evaluation: at most max_sources sources, deterministic, close to the full value.
  um::DistortionOptions some;
  some.max_sources = 100;
  calls = 0;
  const um::Distortion a = um::ground_truth_distortion(shuffled, id, counting, some);
  EXPECT_EQ(a.evaluated_sources, 100);
  EXPECT_LE(calls.load(), 100 + some.diameter_sweeps);
  const um::Distortion b = um::ground_truth_distortion(shuffled, id, geodesics(s), some);
  EXPECT_EQ(a.value, b.value);
  EXPECT_NEAR(a.value, d.value, 0.05);  // measured 0.024 apart (0.459 against 0.483)
}

TEST(CorrespondMeasures, DistortionGroupsSourcesByGroundTruth) {
  const Shape& s = test_shape();
  const Eigen::Index n = s.V.rows();
  // Every source's ground truth is one of 3 vertices: 3 field queries plus the sweeps.
  Eigen::VectorXi gt(n), map(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    gt[i] = static_cast<int>((i % 3) * 100);
    map[i] = static_cast<int>(i);
  }
  gt[5] = -1;  // unknown: excluded
  std::atomic<int> calls{0};
  um::DistortionOptions o;
  o.max_sources = 0;
  o.diameter = 10.0;  // given: no sweeps
  const um::Distortion d = um::ground_truth_distortion(
      map, gt,
      [&](int v) {
        ++calls;
        return unfold::geodesic::edge_graph_distances(s.V, s.F, v);
      },
      o);
  EXPECT_EQ(calls.load(), 3);
  EXPECT_EQ(d.geodesic_queries, 3);
  EXPECT_EQ(d.evaluated_sources, n - 1);
  EXPECT_EQ(d.diameter, 10.0);
  // Matches a direct evaluation of Eq. 9.
  double sum = 0.0;
  for (int g = 0; g < 3; ++g) {
    const Eigen::VectorXd field = unfold::geodesic::edge_graph_distances(s.V, s.F, g * 100);
    for (Eigen::Index i = 0; i < n; ++i)
      if (i != 5 && gt[i] == g * 100) sum += field[map[i]] / 10.0;
  }
  EXPECT_NEAR(d.value, sum / static_cast<double>(n - 1), 1e-12);

  EXPECT_THROW(um::ground_truth_distortion(map, gt.head(n - 1), geodesics(s)), unfold::Error);
  Eigen::VectorXi bad = map;
  bad[0] = static_cast<int>(n);
  EXPECT_THROW(um::ground_truth_distortion(bad, gt, geodesics(s), o), unfold::Error);
}

TEST(CorrespondMeasures, CorrespondenceCostIsInTheUnitInterval) {
  const Shape& s = test_shape();
  const Eigen::Index n = s.V.rows();
  EXPECT_EQ(um::correspondence_cost(s.V, s.V, identity(n)), 0.0);
  std::mt19937 rng(13);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(n) - 1);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXi map(n);
    for (Eigen::Index i = 0; i < n; ++i) map[i] = pick(rng);
    const double c = um::correspondence_cost(s.V, s.V, map);
    EXPECT_GT(c, 0.0);
    EXPECT_LE(c, 1.0);
  }
  // By hand: distances 1 and 3 -> mean 2, max 3.
  Eigen::MatrixXd A(2, 3), B(2, 3);
  A << 0, 0, 0, 0, 0, 0;
  B << 1, 0, 0, 0, 3, 0;
  Eigen::VectorXi map(2);
  map << 0, 1;
  EXPECT_NEAR(um::correspondence_cost(A, B, map), 2.0 / 3.0, 1e-15);
  map << 0, 0;
  EXPECT_EQ(um::correspondence_cost(A, B, map), 1.0);  // all distances equal
  map << 0, 2;
  EXPECT_THROW(um::correspondence_cost(A, B, map), unfold::Error);
}

TEST(CorrespondMeasures, AlignedCopyHasZeroDistortionAndCost) {
  const Shape& s = test_shape();
  std::mt19937 rng(14);
  const Eigen::MatrixXd W = moved(s.V, random_rotation(rng), Eigen::RowVector3d(-4, 0, 1));
  const ua::RigidAlignmentResult r = ua::align_rigidly(W, s.F, s.V, s.F);
  const Eigen::MatrixXd aligned = r.transform.apply(W);
  const Eigen::VectorXi map = ua::correspond_closest_points(aligned, s.V);
  EXPECT_EQ(um::ground_truth_distortion(map, identity(s.V.rows()), geodesics(s)).value, 0.0);
  EXPECT_EQ(um::correspondence_cost(aligned, s.V, map), 0.0);  // round-off is not a cost
}
