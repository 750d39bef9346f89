// Heat-method and exact geodesic distances against analytic distances, farthest-point sampling,
// and the behaviour on several components / unreferenced vertices / degenerate faces.
#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <set>

#include "unfold/common/error.hpp"
#include "unfold/geodesic/exact_geodesics.hpp"
#include "unfold/geodesic/farthest_point_sampling.hpp"
#include "unfold/geodesic/heat_geodesics.hpp"

namespace {

using unfold::geodesic::exact_geodesic_distances;
using unfold::geodesic::HeatGeodesics;

// Unit square grid whose split direction alternates, so no direction is preferred.
void plane(int k, Eigen::MatrixXd& V, Eigen::MatrixXi& F) { unfold::testing::unit_square_grid(k, V, F, true); }

// Unit icosphere (shared test helper).
void icosphere(int levels, Eigen::MatrixXd& V, Eigen::MatrixXi& F) { unfold::testing::unit_icosphere(levels, V, F); }

// Open cylinder of radius 1, z in [0, height]: `around` vertices per ring, rows+1 rings; vertex
// r*around + i at angle 2 pi i / around; diagonals alternate (`around` even).
void cylinder(int around, int rows, double height, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  V.resize(around * (rows + 1), 3);
  F.resize(2 * around * rows, 3);
  for (int r = 0; r <= rows; ++r)
    for (int i = 0; i < around; ++i) {
      const double a = 2 * M_PI * i / around;
      V.row(r * around + i) << std::cos(a), std::sin(a), height * r / rows;
    }
  int f = 0;
  for (int r = 0; r < rows; ++r)
    for (int i = 0; i < around; ++i) {
      const int a = r * around + i, b = r * around + (i + 1) % around, c = a + around, d = b + around;
      if ((i + r) % 2 == 0) {
        F.row(f++) << a, b, d;
        F.row(f++) << a, d, c;
      } else {
        F.row(f++) << a, b, c;
        F.row(f++) << b, d, c;
      }
    }
}

double max_abs_error(const Eigen::VectorXd& d, const Eigen::VectorXd& truth) {
  return (d - truth).cwiseAbs().maxCoeff();
}
double mean_abs_error(const Eigen::VectorXd& d, const Eigen::VectorXd& truth) {
  return (d - truth).cwiseAbs().mean();
}

}  // namespace

// ---- flat plane: geodesic = Euclidean distance --------------------------------------------

TEST(GeodesicExact, PlaneIsEuclideanWithin1e6) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  plane(16, V, F);
  for (int source : {0, 8 * 17 + 8, 3 * 17 + 11}) {
    const Eigen::VectorXd d = exact_geodesic_distances(V, F, source);
    const Eigen::VectorXd truth = (V.rowwise() - V.row(source)).rowwise().norm();
    EXPECT_LT(max_abs_error(d, truth), 1e-6 * truth.maxCoeff()) << "source " << source;
    EXPECT_EQ(d[source], 0.0);
  }
}

TEST(GeodesicHeat, PlaneWithinBoundsOfMaxDistance) {
  // 41 x 41 grid on the unit square, errors relative to the largest distance from the source.
  // Default (Neumann) heat step: max <= 3.5 %, mean <= 1 % (the largest errors sit at the corners,
  // where Neumann conditions bend the field, and on the cut locus). Neumann/Dirichlet averaging:
  // max <= 2.5 %.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  plane(40, V, F);
  const HeatGeodesics heat(V, F);
  unfold::geodesic::HeatGeodesicsOptions averaged;
  averaged.average_boundary_conditions = true;
  const HeatGeodesics heat_averaged(V, F, averaged);
  for (int source : {0, 20 * 41 + 20, 7 * 41 + 30}) {
    const Eigen::VectorXd d = heat.distances(source);
    const Eigen::VectorXd truth = (V.rowwise() - V.row(source)).rowwise().norm();
    EXPECT_LT(max_abs_error(d, truth), 0.035 * truth.maxCoeff()) << "source " << source;
    EXPECT_LT(mean_abs_error(d, truth), 0.01 * truth.maxCoeff()) << "source " << source;
    EXPECT_LT(max_abs_error(heat_averaged.distances(source), truth), 0.025 * truth.maxCoeff()) << "source " << source;
    EXPECT_EQ(d[source], 0.0);
    EXPECT_GE(d.minCoeff(), 0.0);
  }
}

// A strip 800 edges long and 4 wide: the heat from one end underflows to exactly 0 about 400
// edges away, where the distances used to stop growing (4.5 for 8 here). Such sources are solved
// again at a longer heat time, so the far end keeps its distance; a short strip's sources are not.
TEST(GeodesicHeat, FarEndsOfLongShapesKeepTheirDistance) {
  const int length = 800, width = 4;
  Eigen::MatrixXd V((length + 1) * (width + 1), 3);
  Eigen::MatrixXi F(2 * length * width, 3);
  auto id = [&](int x, int y) { return y * (length + 1) + x; };
  for (int y = 0; y <= width; ++y)
    for (int x = 0; x <= length; ++x) V.row(id(x, y)) << x / 100.0, y / 100.0, 0.0;
  int f = 0;
  for (int y = 0; y < width; ++y)
    for (int x = 0; x < length; ++x) {
      F.row(f++) << id(x, y), id(x + 1, y), id(x + 1, y + 1);
      F.row(f++) << id(x, y), id(x + 1, y + 1), id(x, y + 1);
    }
  const HeatGeodesics heat(V, F);
  const Eigen::VectorXd d = heat.distances(0);
  const Eigen::VectorXd truth = (V.rowwise() - V.row(0)).rowwise().norm();
  EXPECT_NEAR(d[id(length, 0)], truth[id(length, 0)], 0.03 * truth.maxCoeff());
  EXPECT_NEAR(d[id(length / 2, width)], truth[id(length / 2, width)], 0.03 * truth.maxCoeff());
  EXPECT_LT(max_abs_error(d, truth), 0.05 * truth.maxCoeff());
  // Monotone along the strip (no flat band at the far end).
  for (int x = 10; x <= length; x += 10) EXPECT_GT(d[id(x, 0)], d[id(x - 10, 0)]) << "x " << x;
  // A source in the middle is 400 edges from either end: solved the usual way, and the short
  // heat time keeps its accuracy near the source.
  const Eigen::VectorXd m = heat.distances(id(length / 2, 2));
  const Eigen::VectorXd truth_m = (V.rowwise() - V.row(id(length / 2, 2))).rowwise().norm();
  EXPECT_LT(max_abs_error(m, truth_m), 0.05 * truth_m.maxCoeff());
  EXPECT_EQ(heat.distances(std::vector<int>{0}).col(0), d);  // the block solve does the same
}

TEST(GeodesicHeat, ManySourcesMatchSingleSolvesAndScaleLinearly) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  plane(20, V, F);
  const HeatGeodesics heat(V, F);
  std::vector<int> sources;
  for (int s = 0; s < 37; ++s) sources.push_back((s * 53) % static_cast<int>(V.rows()));
  const Eigen::MatrixXd D = heat.distances(sources);
  ASSERT_EQ(D.cols(), 37);
  for (int j : {0, 15, 16, 36}) EXPECT_LT((D.col(j) - heat.distances(sources[j])).cwiseAbs().maxCoeff(), 1e-10);
  // Heat time t ~ h^2 makes the method exactly scale-covariant.
  const HeatGeodesics scaled(3.0 * V, F);
  EXPECT_LT((scaled.distances(5) - 3.0 * heat.distances(5)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(unfold::geodesic::heat_geodesic_distances(V, F, 5), heat.distances(5));
}

// ---- sphere: great-circle distance ----------------------------------------------------------

TEST(GeodesicSphere, HeatAndExactMatchGreatCircleDistance) {
  // Unit icosphere, 2562 vertices (edge ~0.076). Bounds, relative to the largest distance (pi):
  // exact within 0.5 % (the polyhedron, not the sphere, is measured: it is inscribed, so its
  // geodesics are shorter by O(h^2)); heat max within 1.5 %, mean within 0.6 %.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(4, V, F);
  ASSERT_EQ(V.rows(), 2562);
  const HeatGeodesics heat(V, F);
  for (int source : {0, 100, 2000}) {
    Eigen::VectorXd truth(V.rows());
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      truth[i] = std::acos(std::clamp(V.row(i).dot(V.row(source)), -1.0, 1.0));
    const Eigen::VectorXd h = heat.distances(source);
    EXPECT_LT(max_abs_error(h, truth), 0.015 * M_PI) << "heat, source " << source;
    EXPECT_LT(mean_abs_error(h, truth), 0.006 * M_PI) << "heat, source " << source;
    if (source == 0) {
      const Eigen::VectorXd e = exact_geodesic_distances(V, F, source);
      EXPECT_LT(max_abs_error(e, truth), 0.005 * M_PI) << "exact";
      EXPECT_LE(e.maxCoeff(), M_PI);
    }
  }
  EXPECT_NEAR(unfold::geodesic::heat_geodesic_diameter(heat).length, M_PI, 0.015 * M_PI);
}

// ---- cylinder: distance on the unrolled side wall ----------------------------------------------

TEST(GeodesicCylinder, HeatAndExactMatchUnrolledDistance) {
  // Open cylinder, radius 1, height 3, 64 x 32 quads (near-isotropic triangles). The polygonal
  // prism is developable: its exact geodesic is the straight line in the unrolled strip whose
  // width per column is the chord 2 sin(pi/64), so exact must match that within 1e-6 of the
  // largest distance; the smooth cylinder's distance (arc length) differs by < 0.1 %. Heat against
  // the smooth distance: max within 3 %, mean within 1 % of the largest distance (the largest
  // errors are on the cut locus, the line opposite the source, which the heat step rounds off).
  const int around = 64, rows = 32;
  const double height = 3.0;
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  cylinder(around, rows, height, V, F);
  const double chord = 2 * std::sin(M_PI / around);
  const HeatGeodesics heat(V, F);
  for (int source : {0, 16 * around + 10}) {
    Eigen::VectorXd prism(V.rows()), smooth(V.rows());
    const int r0 = source / around, i0 = source % around;
    for (int r = 0; r <= rows; ++r)
      for (int i = 0; i < around; ++i) {
        const int steps = std::min(std::abs(i - i0), around - std::abs(i - i0));
        const double dz = height * (r - r0) / rows;
        prism[r * around + i] = std::hypot(steps * chord, dz);
        smooth[r * around + i] = std::hypot(steps * 2 * M_PI / around, dz);
      }
    const Eigen::VectorXd h = heat.distances(source);
    EXPECT_LT(max_abs_error(h, smooth), 0.03 * smooth.maxCoeff()) << "heat, source " << source;
    EXPECT_LT(mean_abs_error(h, smooth), 0.01 * smooth.maxCoeff()) << "heat, source " << source;
    if (source != 0) continue;  // one exact solve keeps the test short
    const Eigen::VectorXd e = exact_geodesic_distances(V, F, source);
    EXPECT_LT(max_abs_error(e, prism), 1e-6 * prism.maxCoeff()) << "exact, source " << source;
    EXPECT_LT(max_abs_error(e, smooth), 1e-3 * smooth.maxCoeff()) << "exact vs smooth, source " << source;
  }
}

// ---- components, unreferenced vertices, degenerate faces --------------------------------------

TEST(GeodesicComponents, OtherComponentsAndUnreferencedVerticesAreInfinite) {
  Eigen::MatrixXd A, B;
  Eigen::MatrixXi FA, FB;
  plane(6, A, FA);  // 49 vertices
  plane(4, B, FB);  // 25 vertices
  const int na = static_cast<int>(A.rows()), nb = static_cast<int>(B.rows());
  // Layout: A, one unreferenced vertex, B shifted away; plus a zero-area face (collinear
  // vertices 0, 1, 2) and a face with a repeated index joining A and B, which must not connect them.
  Eigen::MatrixXd V(na + 1 + nb, 3);
  V << A, Eigen::RowVector3d(5, 5, 5), (B.rowwise() + Eigen::RowVector3d(3, 0, 0));
  Eigen::MatrixXi F(FA.rows() + FB.rows() + 2, 3);
  F << FA, (FB.array() + na + 1).matrix(), Eigen::RowVector3i(0, 1, 2), Eigen::RowVector3i(0, 0, na + 1);
  const auto comps = unfold::geodesic::surface_components(V, F);
  EXPECT_EQ(comps.count, 3);
  EXPECT_EQ(comps.largest_component_vertex(), 0);
  EXPECT_FALSE(comps.referenced[na]);

  const HeatGeodesics heat(V, F);
  const Eigen::VectorXd d = heat.distances(3);
  const Eigen::VectorXd e = exact_geodesic_distances(V, F, 3);
  for (int i = 0; i < V.rows(); ++i) {
    const bool same = i < na;
    EXPECT_EQ(std::isfinite(d[i]), same) << i;
    EXPECT_EQ(std::isfinite(e[i]), same) << i;
  }
  // An unreferenced source: 0 at itself, +inf elsewhere; no crash, no NaN.
  const Eigen::VectorXd u = heat.distances(na);
  const Eigen::VectorXd ue = exact_geodesic_distances(V, F, na);
  EXPECT_EQ(u[na], 0.0);
  EXPECT_EQ(ue[na], 0.0);
  EXPECT_EQ((u.array().isInf()).count(), V.rows() - 1);
  EXPECT_EQ((ue.array().isInf()).count(), V.rows() - 1);
  // The small component on its own.
  const Eigen::VectorXd db = heat.distances(na + 1);
  EXPECT_EQ((db.array().isFinite()).count(), nb);
  EXPECT_THROW(heat.distances(static_cast<int>(V.rows())), unfold::Error);
  EXPECT_THROW(exact_geodesic_distances(V, F, -1), unfold::Error);
  Eigen::MatrixXi bad = FA;
  bad(0, 0) = 1000;
  EXPECT_THROW(HeatGeodesics(A, bad), unfold::Error);
  // Sampling stays in the component of the first sample.
  const auto samples = unfold::geodesic::farthest_point_samples(V, F, 30, na + 1);
  EXPECT_EQ(samples.size(), static_cast<size_t>(nb));  // fewer than asked: the component has 25
  for (int s : samples) EXPECT_GT(s, na);
  EXPECT_EQ(unfold::geodesic::farthest_point_samples(V, F, 5, na), std::vector<int>{na});
}

TEST(GeodesicComponents, NonManifoldVertexIsHandledByBoth) {
  // Two triangles sharing only vertex 0 (a bow tie), plus a fan on the other side.
  Eigen::MatrixXd V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0;
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 0, 3, 4;
  const Eigen::VectorXd e = exact_geodesic_distances(V, F, 2);
  EXPECT_NEAR(e[4], std::sqrt(2.0) + std::sqrt(2.0), 1e-9);  // through the shared vertex
  const Eigen::VectorXd h = HeatGeodesics(V, F).distances(2);
  ASSERT_TRUE(h.array().isFinite().all());
  // The far triangle is reached through vertex 0 only: beyond it, not at zero (an all-zero
  // answer was finite too).
  EXPECT_LT(h[2], h[0]);
  EXPECT_LT(h[0], h[3]);
  EXPECT_LT(h[0], h[4]);
  EXPECT_NEAR(h[4], e[4], 0.5 * e[4]);
}

// One ExactGeodesics for many sources (its setup and junction distances reused) gives exactly
// the one-call distances, on a surface with a junction and two components, sources in both.
TEST(GeodesicComponents, ReusedExactSolverEqualsOneCallPerSource) {
  Eigen::MatrixXd A;
  Eigen::MatrixXi FA;
  plane(4, A, FA);  // 25 vertices
  const int na = static_cast<int>(A.rows());
  // A bow tie (junction at vertex na) beside the plane.
  Eigen::MatrixXd V(na + 5, 3);
  V << A, Eigen::RowVector3d(5, 0, 0), Eigen::RowVector3d(6, 0, 0), Eigen::RowVector3d(6, 1, 0),
      Eigen::RowVector3d(4, 0, 0), Eigen::RowVector3d(4, -1, 0);
  Eigen::MatrixXi F(FA.rows() + 2, 3);
  F << FA, Eigen::RowVector3i(na, na + 1, na + 2), Eigen::RowVector3i(na, na + 3, na + 4);
  unfold::geodesic::ExactGeodesics exact(V, F);
  for (const int source : {na + 2, 0, 12, na + 4, 0, na}) {
    SCOPED_TRACE(source);
    const Eigen::VectorXd once = exact_geodesic_distances(V, F, source);
    const Eigen::VectorXd reused = exact.distances(source);
    ASSERT_EQ(once.size(), reused.size());
    for (Eigen::Index i = 0; i < once.size(); ++i) EXPECT_EQ(once[i], reused[i]) << i;
  }
  // Against the geometry itself (exact_geodesic_distances runs through ExactGeodesics too): the
  // plane is convex, so its distances are Euclidean; the bow tie's are through the junction.
  for (const int source : {0, 12, 24}) {
    const Eigen::VectorXd d = exact.distances(source);
    for (int i = 0; i < na; ++i) EXPECT_NEAR(d[i], (V.row(i) - V.row(source)).norm(), 1e-9) << source << " " << i;
    for (int i = na; i < na + 5; ++i) EXPECT_TRUE(std::isinf(d[i])) << source << " " << i;
  }
  const Eigen::VectorXd tie = exact.distances(na + 2);  // from (6, 1, 0)
  const double r2 = std::sqrt(2.0);
  const std::vector<double> expected = {r2, 1.0, 0.0, r2 + 1.0, r2 + r2};
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(tie[na + k], expected[k], 1e-9) << k;
  EXPECT_TRUE(std::isinf(tie[0]));
  EXPECT_THROW(exact.distances(-1), unfold::Error);
}

// ---- farthest-point sampling ----------------------------------------------------------------

TEST(GeodesicSampling, DistinctDeterministicAndEvenOnAGrid) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  plane(30, V, F);
  const HeatGeodesics heat(V, F);
  const auto a = unfold::geodesic::farthest_point_sampling(heat, 16, 0);
  const auto b = unfold::geodesic::farthest_point_sampling(heat, 16, 0);
  ASSERT_EQ(a.samples.size(), 16u);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.distances, b.distances);
  EXPECT_EQ(std::set<int>(a.samples.begin(), a.samples.end()).size(), 16u);
  EXPECT_EQ(a.samples[0], 0);
  EXPECT_EQ(a.samples[1], 30 * 31 + 30);  // the opposite corner
  EXPECT_EQ(a.samples, unfold::geodesic::farthest_point_samples(V, F, 16, 0));
  // Symmetric distance matrix with zero diagonal, close to Euclidean (heat error 2 %).
  EXPECT_EQ(a.distances, a.distances.transpose());
  EXPECT_EQ(a.distances.diagonal().cwiseAbs().maxCoeff(), 0.0);
  // Even coverage. Greedy farthest-point sampling keeps the covering radius below the smallest
  // distance between samples (the 2-approximation of k-center); measured with Euclidean distances
  // (= geodesics on the plane) up to the heat error.
  double min_pair = 1e9;
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < i; ++j)
      min_pair = std::min(min_pair, (V.row(a.samples[i]) - V.row(a.samples[j])).norm());
  double radius = 0.0;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    double nearest = 1e9;
    for (int s : a.samples) nearest = std::min(nearest, (V.row(v) - V.row(s)).norm());
    radius = std::max(radius, nearest);
  }
  EXPECT_LE(radius, 1.05 * min_pair);
  EXPECT_LT(radius, 0.25);  // an even 4 x 4 layout has radius ~0.18
  EXPECT_NEAR(a.radius, radius, 0.03);
  // Closed quadrants (samples on the middle lines count for both sides): 3 or more each.
  for (int qx = 0; qx < 2; ++qx)
    for (int qy = 0; qy < 2; ++qy) {
      int count = 0;
      for (int s : a.samples)
        if ((qx ? V(s, 0) >= 0.5 - 1e-9 : V(s, 0) <= 0.5 + 1e-9) && (qy ? V(s, 1) >= 0.5 - 1e-9 : V(s, 1) <= 0.5 + 1e-9))
          ++count;
      EXPECT_GE(count, 3) << "quadrant " << qx << qy;
    }
  // Asking for every vertex returns each exactly once.
  Eigen::MatrixXd Vs;
  Eigen::MatrixXi Fs;
  plane(3, Vs, Fs);
  auto all = unfold::geodesic::farthest_point_samples(Vs, Fs, 100, 5);
  EXPECT_EQ(all.size(), 16u);
  EXPECT_EQ(std::set<int>(all.begin(), all.end()).size(), 16u);
  EXPECT_THROW(unfold::geodesic::farthest_point_samples(Vs, Fs, 0, 0), unfold::Error);
}
