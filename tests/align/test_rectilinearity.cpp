// Tests of the rectilinear frame (src/unfold/align/rectilinearity) and of the CM-BOF pose
// normalization that chooses between it and the principal frame (descriptor::normalize_pose).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "test_helpers.hpp"
#include "unfold/align/rectilinearity.hpp"
#include "unfold/descriptor/depth_images.hpp"

using namespace unfold::align;

namespace {

using unfold::testing::box;

Eigen::Matrix3d some_rotation() {
  return (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) * Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

long covered_pixels(const Eigen::MatrixXd& W, const Eigen::MatrixXi& F) {
  Eigen::Matrix<double, Eigen::Dynamic, 3> axes = Eigen::Matrix3d::Identity();
  long n = 0;
  for (const auto& image : unfold::descriptor::render_depth_images(W, F, axes, 256))
    n += std::count_if(image.depth.begin(), image.depth.end(), [](float d) { return d > 0.0f; });
  return n;
}

}  // namespace

TEST(Rectilinearity, ProjectedAreaOfAnAxisAlignedBoxIsItsArea) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  box(1.0, 2.0, 3.0, V, F);
  EXPECT_NEAR(projected_area_l1(V, F, Eigen::Matrix3d::Identity()), 2 * (2.0 + 3.0 + 6.0), 1e-12);
  // Turned, every facet shows on more than one plane.
  EXPECT_GT(projected_area_l1(V, F, some_rotation()), 22.0 * 1.05);
}

TEST(Rectilinearity, FindsTheAxesOfATurnedBox) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  box(1.0, 2.0, 3.0, V, F);
  const Eigen::Matrix3d Q = some_rotation();
  const Eigen::MatrixXd turned = V * Q.transpose();
  const RectilinearFrame r = rectilinear_frame(turned, F);
  EXPECT_NEAR(r.surface_area, 22.0, 1e-12);
  EXPECT_NEAR(r.projected_area, 22.0, 1e-6);
  EXPECT_NEAR(r.rectilinearity, 1.0, 1e-6);
  EXPECT_NEAR(r.rotation.determinant(), 1.0, 1e-12);
  // rotation * Q maps the box's axes onto the coordinate axes: a signed permutation matrix.
  const Eigen::Matrix3d P = r.rotation * Q;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(P.row(i).cwiseAbs().maxCoeff(), 1.0, 1e-5) << P;
  // Deterministic.
  EXPECT_EQ(rectilinear_frame(turned, F).rotation, r.rotation);
}

TEST(Rectilinearity, RejectsBadInput) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  box(1.0, 1.0, 1.0, V, F);
  using unfold::testing::error_of;
  EXPECT_NE(error_of([&] { rectilinear_frame(V, F, {.starts = -1}); }).find("starts"), std::string::npos);
  Eigen::MatrixXi bad = F;
  bad(0, 0) = 8;
  EXPECT_NE(error_of([&] { rectilinear_frame(V, bad); }).find("out of range"), std::string::npos);
  const Eigen::MatrixXd flat = Eigen::MatrixXd::Zero(8, 3);
  EXPECT_NE(error_of([&] { rectilinear_frame(flat, F); }).find("zero area"), std::string::npos);
  Eigen::MatrixXd nan = V;
  nan(3, 1) = std::nan("");
  EXPECT_NE(error_of([&] { projected_area_l1(nan, F, Eigen::Matrix3d::Identity()); }).find("non-finite"), std::string::npos);
}

TEST(Rectilinearity, PoseNormalizationPicksTheFrameWithLessSilhouette) {
  using unfold::descriptor::normalize_pose;
  using unfold::descriptor::PoseNormalization;
  // A square prism: its two short axes have equal second moments, so PCA leaves it turned about
  // its long axis by whatever angle rounding gives; seen side-on, a turned square shows up to
  // sqrt(2) times its width. Its rectilinear pose has every face along the axes.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  box(2.0, 0.5, 0.5, V, F);
  const Eigen::MatrixXd turned = V * some_rotation().transpose();
  const Eigen::MatrixXd pca = normalize_pose(turned, F, PoseNormalization::pca);
  const Eigen::MatrixXd chosen = normalize_pose(turned, F, PoseNormalization::pca_or_rectilinear);
  EXPECT_EQ(pca, normalize_pose(turned, F));
  EXPECT_LT(covered_pixels(chosen, F), covered_pixels(pca, F));
  // In the chosen pose the corner (0, 0, 0), centred at (-1, -0.25, -0.25), lies on the axes'
  // directions: its coordinates are +-(1, 0.25, 0.25) / radius in some order.
  const double radius = std::sqrt(1.0 + 2 * 0.25 * 0.25);
  Eigen::Vector3d corner = chosen.row(0).cwiseAbs().transpose();
  std::sort(corner.data(), corner.data() + 3);
  EXPECT_NEAR(corner[0], 0.25 / radius, 1e-6);
  EXPECT_NEAR(corner[1], 0.25 / radius, 1e-6);
  EXPECT_NEAR(corner[2], 1.0 / radius, 1e-6);
  // Same centre and scale rule as the principal frame: the farthest vertex at distance 1.
  EXPECT_NEAR(chosen.rowwise().norm().maxCoeff(), 1.0, 1e-12);
}
