#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cstdio>
#include <cmath>

#include "mds/mds_test_util.hpp"
#include "test_helpers.hpp"
#include "unfold/align/rigid_alignment.hpp"
#include "unfold/common/error.hpp"
#include "unfold/geodesic/edge_graph_distance.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/mds/farthest_point_samples.hpp"
#include "unfold/mds/mds_canonical_form.hpp"

using namespace unfold::mds;
using unfold::SourceDistances;
using namespace unfold::mds_test;

namespace {

// An open tube of radius r around a centreline in the z = 0 plane: straight along +x for L1, a
// 90-degree bend of radius Rb towards +y, straight along +y for L2. `ring` vertices per ring,
// rings about one ring-edge apart; ring i holds vertices i*ring .. i*ring+ring-1, vertex 0 of every
// ring on the +z side.
struct Tube {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  int rings = 0, ring = 0;
};

Tube bent_tube(double r = 0.25, double L1 = 1.5, double Rb = 0.75, double L2 = 1.5, int ring = 16) {
  const double pi = std::acos(-1.0);
  const double length = L1 + 0.5 * pi * Rb + L2;
  const double step = 2 * pi * r / ring;
  Tube t;
  t.ring = ring;
  t.rings = static_cast<int>(std::ceil(length / step)) + 1;
  t.V.resize(t.rings * ring, 3);
  for (int i = 0; i < t.rings; ++i) {
    const double s = length * i / (t.rings - 1);
    Eigen::Vector3d p, T;
    if (s <= L1) {
      p << s, 0, 0;
      T << 1, 0, 0;
    } else if (s <= L1 + 0.5 * pi * Rb) {
      const double a = (s - L1) / Rb;
      p << L1 + Rb * std::sin(a), Rb - Rb * std::cos(a), 0;
      T << std::cos(a), std::sin(a), 0;
    } else {
      p << L1 + Rb, Rb + (s - L1 - 0.5 * pi * Rb), 0;
      T << 0, 1, 0;
    }
    const Eigen::Vector3d N(0, 0, 1), B = T.cross(N);
    for (int k = 0; k < ring; ++k) {
      const double th = 2 * pi * k / ring;
      t.V.row(i * ring + k) = (p + r * (std::cos(th) * N + std::sin(th) * B)).transpose();
    }
  }
  t.F.resize(2 * (t.rings - 1) * ring, 3);
  int f = 0;
  for (int i = 0; i + 1 < t.rings; ++i)
    for (int k = 0; k < ring; ++k) {
      const int a = i * ring + k, b = i * ring + (k + 1) % ring, c = a + ring, d = b + ring;
      t.F.row(f++) << a, b, d;
      t.F.row(f++) << a, d, c;
    }
  return t;
}

SourceDistances edge_graph(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  return [&V, &F](int s) { return unfold::geodesic::edge_graph_distances(V, F, s); };
}

SourceDistances euclidean(const Eigen::MatrixXd& V) {
  return [&V](int s) { return Eigen::VectorXd((V.rowwise() - V.row(s)).rowwise().norm()); };
}

const MdsMethod kMethods[] = {MdsMethod::Classical, MdsMethod::LeastSquares, MdsMethod::Landmark};

}  // namespace

TEST(MdsCanonicalForm, EuclideanDistancesGiveBackTheInputUpToRigidMotion) {
  // With exact Euclidean distances every method is exact, so this checks vertex count and order,
  // the sample-and-place path, scale (input units), centring and the handedness rule.
  const Tube t = bent_tube(0.25, 1.0, 0.5, 1.0, 10);
  const int n = static_cast<int>(t.V.rows());
  for (MdsMethod m : kMethods)
    for (int samples : {1000, 30}) {
      MdsOptions o;
      o.samples = samples;
      const Eigen::MatrixXd X = mds_canonical_form(t.V, t.F, m, euclidean(t.V), o);
      ASSERT_EQ(X.rows(), n) << to_string(m);
      ASSERT_EQ(X.cols(), 3);
      EXPECT_LT(unfold::align::aligned_rms_distance(t.V, X), 1e-8) << to_string(m) << " samples " << samples;
      EXPECT_LT(X.colwise().mean().norm(), 1e-12);
    }
}

TEST(MdsCanonicalForm, BentTubeComesOutStraighter) {
  const Tube t = bent_tube();
  const int n = static_cast<int>(t.V.rows());
  const int a = 0, b = (t.rings - 1) * t.ring;  // vertex 0 of the first and of the last ring
  const double g = unfold::geodesic::edge_graph_distances(t.V, t.F, a)[b];
  const double ratio_in = (t.V.row(a) - t.V.row(b)).norm() / g;
  EXPECT_LT(ratio_in, 0.8);
  for (MdsMethod m : kMethods)
    for (int samples : {1000, 120}) {
      MdsOptions o;
      o.samples = samples;
      const Eigen::MatrixXd X = mds_canonical_form(t.V, t.F, m, edge_graph(t.V, t.F), o);
      ASSERT_EQ(X.rows(), n);
      ASSERT_TRUE(X.allFinite());
      const double ratio_out = (X.row(a) - X.row(b)).norm() / g;
      std::printf("  %-13s samples %4d: end-to-end / geodesic %.3f (input %.3f)\n", to_string(m), samples, ratio_out,
                  ratio_in);
      EXPECT_GT(ratio_out, 0.93) << to_string(m) << " samples " << samples;
      EXPECT_LT(std::abs(ratio_out - 1), std::abs(ratio_in - 1)) << to_string(m);
      // Ring structure kept: every ring stays a ring (order preserved); MDS inflates it (input radius
      // 0.25, geodesic half-circumference pi r), as it distorts details.
      for (int i : {0, t.rings / 2, t.rings - 1}) {
        const Eigen::MatrixXd R = X.middleRows(i * t.ring, t.ring);
        const Eigen::RowVector3d c = R.colwise().mean();
        const double radius = (R.rowwise() - c).rowwise().norm().mean();
        EXPECT_GT(radius, 0.15) << to_string(m) << " ring " << i;
        EXPECT_LT(radius, 0.7) << to_string(m) << " ring " << i;
      }
    }
}

TEST(MdsCanonicalForm, LeastSquaresFitsGeodesicsBetterThanClassical) {
  const Tube t = bent_tube();
  const SourceDistances geo = edge_graph(t.V, t.F);
  auto rel_error = [&](const Eigen::MatrixXd& X) {
    double num = 0, den = 0;
    for (int s = 0; s < t.V.rows(); s += 37) {
      const Eigen::VectorXd d = geo(s);
      const Eigen::VectorXd e = (X.rowwise() - X.row(s)).rowwise().norm();
      num += (e - d).squaredNorm();
      den += d.squaredNorm();
    }
    return std::sqrt(num / den);
  };
  for (int samples : {1000, 120}) {  // all vertices; samples + placement of the others
    MdsOptions o;
    o.samples = samples;
    const double classical = rel_error(mds_canonical_form(t.V, t.F, MdsMethod::Classical, geo, o));
    const double ls = rel_error(mds_canonical_form(t.V, t.F, MdsMethod::LeastSquares, geo, o));
    std::printf("  samples %4d: relative distance error classical %.4f, least-squares %.4f\n", samples, classical, ls);
    EXPECT_LT(ls, classical) << "samples " << samples;
    EXPECT_LT(ls, 0.1);
  }
}

TEST(MdsCanonicalForm, UnreachableComponentsRideAlongRigidly) {
  // The tube, plus a small closed tetrahedron far away, plus a vertex in no triangle.
  const Tube t = bent_tube();
  const int nt = static_cast<int>(t.V.rows());
  Eigen::MatrixXd V(nt + 5, 3);
  V.topRows(nt) = t.V;
  V.row(nt) << 10, 0, 0;
  V.row(nt + 1) << 11, 0, 0;
  V.row(nt + 2) << 10, 1, 0;
  V.row(nt + 3) << 10, 0, 1;
  V.row(nt + 4) << -5, 5, 5;
  Eigen::MatrixXi F(t.F.rows() + 4, 3);
  F.topRows(t.F.rows()) = t.F;
  F.bottomRows(4) << nt, nt + 2, nt + 1, nt, nt + 1, nt + 3, nt, nt + 3, nt + 2, nt + 1, nt + 2, nt + 3;
  for (MdsMethod m : kMethods) {
    MdsOptions o;
    o.samples = 150;
    const Eigen::MatrixXd X = mds_canonical_form(V, F, m, edge_graph(V, F), o);
    ASSERT_EQ(X.rows(), nt + 5);
    ASSERT_TRUE(X.allFinite()) << to_string(m);
    EXPECT_EQ(X, mds_canonical_form(V, F, m, edge_graph(V, F), o)) << "deterministic";
    EXPECT_LT(X.colwise().mean().norm(), 1e-12);
    // The minor pieces keep their shape and their placement relative to each other.
    const Eigen::MatrixXd minor_in = V.bottomRows(5), minor_out = X.bottomRows(5);
    EXPECT_LT((euclidean_distances(minor_in, minor_in) - euclidean_distances(minor_out, minor_out)).cwiseAbs().maxCoeff(),
              1e-9);
    // The main component is still unfolded as without the extra pieces (up to translation).
    const Eigen::MatrixXd alone = mds_canonical_form(t.V, t.F, m, edge_graph(t.V, t.F), o);
    EXPECT_LT(unfold::align::aligned_rms_distance(alone, X.topRows(nt)), 1e-9) << to_string(m);
  }
}

TEST(MdsCanonicalForm, DeterministicAndRejectsBadInput) {
  const Tube t = bent_tube(0.25, 1.0, 0.5, 1.0, 10);
  MdsOptions o;
  o.samples = 40;
  const Eigen::MatrixXd X0 = mds_canonical_form(t.V, t.F, MdsMethod::Landmark, edge_graph(t.V, t.F), o);
  EXPECT_EQ(X0, mds_canonical_form(t.V, t.F, MdsMethod::Landmark, edge_graph(t.V, t.F), o));
  o.samples = 3;
  EXPECT_THROW(mds_canonical_form(t.V, t.F, MdsMethod::Landmark, edge_graph(t.V, t.F), o), unfold::Error);
  o.samples = 40;
  const SourceDistances short_rows = [](int) { return Eigen::VectorXd::Zero(5).eval(); };
  EXPECT_THROW(mds_canonical_form(t.V, t.F, MdsMethod::Classical, short_rows, o), unfold::Error);
  const SourceDistances nan_rows = [&](int) {
    return Eigen::VectorXd::Constant(t.V.rows(), std::numeric_limits<double>::quiet_NaN()).eval();
  };
  EXPECT_THROW(mds_canonical_form(t.V, t.F, MdsMethod::LeastSquares, nan_rows, o), unfold::Error);
  Eigen::MatrixXi Fbad = t.F;
  Fbad(0, 0) = static_cast<int>(t.V.rows());
  EXPECT_THROW(mds_canonical_form(t.V, Fbad, MdsMethod::Classical, edge_graph(t.V, t.F), o), unfold::Error);
  EXPECT_THROW(mds_canonical_form(t.V, Eigen::MatrixXi(0, 3), MdsMethod::Classical, edge_graph(t.V, t.F), o),
               unfold::Error);
  EXPECT_EQ(mds_method_from_string("least-squares"), MdsMethod::LeastSquares);
  EXPECT_THROW(mds_method_from_string("lsmds"), unfold::Error);
}

TEST(MdsFarthestPointSamples, PicksExtremesThenMiddlesOnALine) {
  // 11 points on a line at x = 0..10 (Euclidean distances), candidates = all.
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(11, 3);
  for (int i = 0; i < 11; ++i) P(i, 0) = i;
  int calls = 0;
  const SourceDistances geo = [&](int s) {
    ++calls;
    return Eigen::VectorXd((P.rowwise() - P.row(s)).rowwise().norm());
  };
  const FarthestPointSamples f = farthest_point_samples(11, 3, geo, 0);
  ASSERT_EQ(f.ids.size(), 3u);
  EXPECT_EQ(calls, 4);
  EXPECT_TRUE((f.ids[0] == 0 && f.ids[1] == 10) || (f.ids[0] == 10 && f.ids[1] == 0));
  EXPECT_EQ(f.ids[2], 5);
  ASSERT_EQ(f.distances.rows(), 3);
  ASSERT_EQ(f.distances.cols(), 11);
  EXPECT_EQ(f.distances(2, 8), 3.0);
  // Restricted candidates: columns are the sorted candidates.
  const FarthestPointSamples g = farthest_point_samples(11, 20, geo, 5, {7, 2, 4, 2});
  EXPECT_EQ(g.candidates, (std::vector<int>{2, 4, 7}));
  ASSERT_EQ(g.ids.size(), 3u);
  for (size_t k = 0; k < g.ids.size(); ++k) EXPECT_EQ(g.candidates[g.sample_columns[k]], g.ids[k]);
  EXPECT_EQ(g.distances.cols(), 3);
}

// Timing on a SCAPE mesh (12.5K vertices) with edge-graph geodesics and 1000 samples. Disabled by
// default; run with --gtest_also_run_disabled_tests --gtest_filter=MdsTiming.*
TEST(MdsTiming, DISABLED_ScapeMesh000) {
  const std::string dir = unfold::testing::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "shared data absent";
  const auto mesh = unfold::io::read_surface(dir + "/scape/mesh000.off.xz");
  double geodesic_seconds = 0;
  int calls = 0;
  const SourceDistances geo = [&](int s) {
    const auto t0 = std::chrono::steady_clock::now();
    Eigen::VectorXd d = unfold::geodesic::edge_graph_distances(mesh.V, mesh.F, s);
    geodesic_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++calls;
    return d;
  };
  const double g_in = unfold::geodesic::edge_graph_diameter(mesh.V, mesh.F);
  for (MdsMethod m : kMethods) {
    geodesic_seconds = 0;
    calls = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd X = mds_canonical_form(mesh.V, mesh.F, m, geo, MdsOptions{});
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(X.allFinite());
    const double extent = (X.colwise().maxCoeff() - X.colwise().minCoeff()).norm();
    std::printf("%-14s n=%ld total %.2f s (geodesic callback %.2f s in %d calls, MDS %.2f s), bbox diag %.3f "
                "(input geodesic diameter %.3f)\n",
                to_string(m), static_cast<long>(mesh.V.rows()), total, geodesic_seconds, calls, total - geodesic_seconds,
                extent, g_in);
  }
}
