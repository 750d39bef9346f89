#include <gtest/gtest.h>

#include "unfold/energy/tet_volume.hpp"

using namespace unfold::energy;

namespace {
Eigen::Matrix<double, 12, 1> sample_tet() {
  Eigen::Matrix<double, 12, 1> x;
  x << 0.1, -0.2, 0.05, 1.2, 0.1, -0.1, 0.2, 0.9, 0.15, -0.05, 0.3, 1.1;
  return x;
}
double vol_of(const Eigen::Matrix<double, 12, 1>& x) {
  return tet_volume(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9));
}
}  // namespace

TEST(TetVolume, UnitTetHasOneSixth) {
  EXPECT_NEAR(tet_volume({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(tet_volume({0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}), -1.0 / 6.0, 1e-15);
}

TEST(TetVolume, GradientMatchesFiniteDifferences) {
  const auto x = sample_tet();
  const auto g = tet_volume_gradient(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9));
  const double h = 1e-6;
  for (int i = 0; i < 12; ++i) {
    auto xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    EXPECT_NEAR(g[i], (vol_of(xp) - vol_of(xm)) / (2 * h), 1e-9) << "entry " << i;
  }
}

TEST(TetVolume, HessianMatchesFiniteDifferencesOfGradient) {
  const auto x = sample_tet();
  const auto H = tet_volume_hessian(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9));
  EXPECT_LT((H - H.transpose()).norm(), 1e-14);
  const double h = 1e-6;
  for (int j = 0; j < 12; ++j) {
    auto xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const auto gp = tet_volume_gradient(xp.segment<3>(0), xp.segment<3>(3), xp.segment<3>(6), xp.segment<3>(9));
    const auto gm = tet_volume_gradient(xm.segment<3>(0), xm.segment<3>(3), xm.segment<3>(6), xm.segment<3>(9));
    const Eigen::Matrix<double, 12, 1> fd = (gp - gm) / (2 * h);
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(H(i, j), fd[i], 1e-8) << "entry " << i << "," << j;
  }
}
