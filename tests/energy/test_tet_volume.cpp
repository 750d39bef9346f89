#include <gtest/gtest.h>

#include "test_helpers.hpp"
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
  const Eigen::VectorXd fd = unfold::testing::central_difference_gradient(
      [](const Eigen::VectorXd& y) { return vol_of(y); }, x);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(g[i], fd[i], 1e-9) << "entry " << i;
}

TEST(TetVolume, HessianMatchesFiniteDifferencesOfGradient) {
  const auto x = sample_tet();
  const auto H = tet_volume_hessian(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9));
  EXPECT_LT((H - H.transpose()).norm(), 1e-14);
  const Eigen::MatrixXd fd = unfold::testing::central_difference_jacobian(
      [](const Eigen::VectorXd& y) {
        return Eigen::VectorXd(tet_volume_gradient(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6), y.segment<3>(9)));
      },
      x);
  for (int j = 0; j < 12; ++j)
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(H(i, j), fd(i, j), 1e-8) << "entry " << i << "," << j;
}
