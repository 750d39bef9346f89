// Eq. 7 with heat geodesics and Eq. 8 (geodesic error A).
#include <gtest/gtest.h>

#include <cstdlib>

#include <cmath>

#include "unfold/common/error.hpp"
#include "unfold/geodesic/heat_geodesics.hpp"
#include "unfold/metrics/geodesic_metrics.hpp"
#include "unfold/metrics/surface_measures.hpp"

namespace {

using namespace unfold::metrics;

// (k+1)^2 vertices on [0,w] x [0,1], alternating diagonals.
void sheet(int k, double w, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  V.resize((k + 1) * (k + 1), 3);
  F.resize(2 * k * k, 3);
  for (int y = 0; y <= k; ++y)
    for (int x = 0; x <= k; ++x) V.row(y * (k + 1) + x) << w * x / k, double(y) / k, 0;
  int f = 0;
  for (int y = 0; y < k; ++y)
    for (int x = 0; x < k; ++x) {
      const int a = y * (k + 1) + x, b = a + 1, c = a + k + 1, d = c + 1;
      if ((x + y) % 2 == 0) {
        F.row(f++) << a, b, d;
        F.row(f++) << a, d, c;
      } else {
        F.row(f++) << a, b, c;
        F.row(f++) << b, d, c;
      }
    }
}

// The sheet rolled isometrically (up to the chord error) around the y axis into a half cylinder:
// x in [0, w] maps to the angle x / R with R = w / pi.
Eigen::MatrixXd roll(const Eigen::MatrixXd& flat, double w) {
  const double R = w / M_PI;
  Eigen::MatrixXd V = flat;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const double a = flat(i, 0) / R;
    V(i, 0) = R * std::sin(a);
    V(i, 2) = R * (1 - std::cos(a));
  }
  return V;
}

}  // namespace

TEST(GeodesicMetrics, MatrixDifferenceIsZeroForProportionalMatrices) {
  std::srand(7);  // Eigen's Random draws from std::rand: the same matrix whatever ran before
  Eigen::MatrixXd G = Eigen::MatrixXd::Random(7, 7).cwiseAbs();
  G = (G + G.transpose()).eval();
  EXPECT_EQ(normalized_matrix_difference(G, G), 0.0);
  EXPECT_LT(normalized_matrix_difference(3.5 * G, G), 1e-15);
  Eigen::MatrixXd E = G;
  E(0, 1) = E(1, 0) = G(0, 1) + 1.0;
  EXPECT_GT(normalized_matrix_difference(E, G), 0.01);
  EXPECT_NEAR(normalized_matrix_difference(G, -G), 2.0, 1e-12);  // opposite directions
  EXPECT_THROW(normalized_matrix_difference(G, Eigen::MatrixXd::Zero(3, 3)), unfold::Error);
}

TEST(GeodesicMetrics, FlatPlaneInItsOwnPoseHasZeroError) {
  // Canonical pose = original pose of a flat plane: E = G. With exact geodesics A is 0 up to
  // rounding (bound 1e-6). With heat geodesics A is the heat error alone: 0.018 on this 31 x 31
  // grid (0.027 at 21 x 21, 0.015 at 41 x 41), bound 0.025; the paper's canonical poses score
  // 0.40-0.74, so this floor is small.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  sheet(30, 1.0, V, F);
  GeodesicErrorOptions exact;
  exact.samples = 12;
  exact.method = GeodesicMethod::exact;
  const GeodesicErrorResult e = geodesic_error(V, V, F, exact);
  EXPECT_EQ(e.samples.size(), 12u);
  EXPECT_LT(e.value, 1e-6);
  EXPECT_NEAR(e.max_geodesic, std::sqrt(2.0), 1e-6);  // the first two samples are opposite corners
  const GeodesicErrorResult h = geodesic_error(V, V, F, {});  // default: 1000 samples, heat
  EXPECT_EQ(h.samples.size(), 961u);                          // the whole grid
  EXPECT_LT(h.value, 0.025);
  EXPECT_NEAR(h.max_geodesic, std::sqrt(2.0), 0.035 * std::sqrt(2.0));
  // Scale-free: a scaled canonical pose has the same A.
  EXPECT_NEAR(geodesic_error(V, 2.5 * V, F, exact).value, e.value, 1e-9);
  EXPECT_NEAR(geodesic_error(V, 2.5 * V, F, {}).value, h.value, 1e-9);
}

TEST(GeodesicMetrics, BentSheetIsPositiveAndItsUnrollingIsNearZero) {
  // Original: a 3 x 1 sheet rolled into a half cylinder. Its Euclidean distances are shorter than
  // its geodesics, so A(original, original) is clearly positive (0.117, bound > 0.08); the
  // unrolled flat sheet is the ideal canonical pose, E = G up to the chord error and the heat
  // error (0.016, bound 0.025).
  const double w = 3.0;
  Eigen::MatrixXd flat;
  Eigen::MatrixXi F;
  sheet(30, w, flat, F);
  const Eigen::MatrixXd bent = roll(flat, w);
  GeodesicErrorOptions opt;
  opt.samples = 60;
  const double a_bent = geodesic_error(bent, bent, F, opt).value;
  const double a_flat = geodesic_error(bent, flat, F, opt).value;
  EXPECT_GT(a_bent, 0.08);
  EXPECT_LT(a_flat, 0.025);
  // Stretch: unrolling is an isometry, so S ~ 0 for both versions of Eq. 7 (measured 0.040 and
  // 0.041 %; bound 0.1 %).
  EXPECT_NEAR(stretch_percent_heat(bent, flat, F), 0.0, 0.1);
  EXPECT_NEAR(stretch_percent(bent, flat, F), 0.0, 0.1);
  EXPECT_THROW(geodesic_error(bent, flat.topRows(10), F, opt), unfold::Error);
}

TEST(GeodesicMetrics, StretchOfScaledCopyIsTheScale) {
  // The heat method is exactly scale-covariant (t ~ h^2), so S is 14 % to rounding.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  sheet(12, 2.0, V, F);
  EXPECT_NEAR(stretch_percent_heat(V, 1.14 * V, F), 14.0, 1e-6);
  // The same from a heat solver built once on the original (as bench/paper_table1 reuses it).
  const unfold::geodesic::HeatGeodesics heat(V, F);
  EXPECT_NEAR(stretch_percent_heat(heat, 1.14 * V, F), 14.0, 1e-6);
  EXPECT_THROW(stretch_percent_heat(heat, V.topRows(5), F), unfold::Error);
  const Extent x = extent(1.14 * V, F);
  EXPECT_NEAR(x.size()[0], 2.28, 1e-12);
  EXPECT_NEAR(x.diagonal(), 1.14 * std::sqrt(5.0), 1e-12);
}
