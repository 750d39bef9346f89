#include <gtest/gtest.h>

#include <cstdlib>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <random>

#include "align_test_shapes.hpp"
#include "unfold/align/align_rigidly.hpp"
#include "unfold/align/icp.hpp"
#include "unfold/align/pca_alignment.hpp"

namespace ua = unfold::align;
using unfold::testing::align::bumpy_ellipsoid;
using unfold::testing::align::moved;
using unfold::testing::align::random_rotation;
using unfold::testing::align::Shape;
using unfold::testing::align::test_shape;

namespace {
double max_error(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return (A - B).rowwise().norm().maxCoeff();
}
}  // namespace

TEST(AlignPca, FramesFollowTheShape) {
  const Shape& s = test_shape();
  std::mt19937 rng(1);
  const Eigen::Matrix3d R = random_rotation(rng);
  const Eigen::RowVector3d t(4, -1, 2);
  for (bool area : {false, true}) {
    const ua::PrincipalFrame a = area ? ua::principal_frame(s.V, s.F) : ua::principal_frame(s.V);
    const Eigen::MatrixXd W = moved(s.V, R, t);
    const ua::PrincipalFrame b = area ? ua::principal_frame(W, s.F) : ua::principal_frame(W);
    EXPECT_NEAR(a.axes.determinant(), 1.0, 1e-12);
    EXPECT_GT(a.variances[0], a.variances[1]);
    EXPECT_GT(a.variances[1], a.variances[2]);
    EXPECT_LT((a.variances - b.variances).norm(), 1e-10 * a.variances.norm());
    EXPECT_LT((a.centre * R.transpose() + t - b.centre).norm(), 1e-10);
    // Axes agree up to sign.
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::abs((R * a.axes.col(k)).dot(b.axes.col(k))), 1.0, 1e-9);
  }
  // The longest axis of the ellipsoid is x.
  EXPECT_NEAR(std::abs(ua::principal_frame(s.V, s.F).axes(0, 0)), 1.0, 0.05);
}

TEST(AlignPca, HypothesesAreTheSignedAxisPermutations) {
  ua::PrincipalFrame a, b;
  std::mt19937 rng(2);
  a.axes = random_rotation(rng);
  b.axes = random_rotation(rng);
  a.centre << 1, 2, 3;
  b.centre << -1, 0, 5;
  a.variances << 3, 2, 1;
  b.variances << 12, 8, 4;
  const auto proper = ua::pca_hypotheses(a, b);
  ASSERT_EQ(proper.size(), 24u);
  for (const auto& T : proper) {
    EXPECT_NEAR(T.R.determinant(), 1.0, 1e-12);
    EXPECT_LT((T.R * T.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_LT((T.apply(a.centre) - b.centre).norm(), 1e-12);
    // Each source axis lands on a target axis up to sign.
    const Eigen::Matrix3d P = b.axes.transpose() * T.R * a.axes;
    EXPECT_NEAR(P.cwiseAbs().sum(), 3.0, 1e-12);
    EXPECT_EQ(T.scale, 1.0);
  }
  for (size_t i = 0; i < proper.size(); ++i)
    for (size_t j = i + 1; j < proper.size(); ++j) EXPECT_GT((proper[i].R - proper[j].R).norm(), 0.5);
  EXPECT_LT((proper[0].R - b.axes * a.axes.transpose()).norm(), 1e-12);  // axes matched in order first

  ua::PcaOptions o;
  o.allow_reflections = true;
  o.normalize_scale = true;
  const auto all = ua::pca_hypotheses(a, b, o);
  ASSERT_EQ(all.size(), 48u);
  for (size_t h = 0; h < all.size(); ++h) {
    EXPECT_NEAR(all[h].R.determinant(), h < 24 ? 1.0 : -1.0, 1e-12);
    EXPECT_NEAR(all[h].scale, 2.0, 1e-12);
    EXPECT_LT((all[h].apply(a.centre) - b.centre).norm(), 1e-12);
  }
}

TEST(AlignIcp, ConvergesFromASmallPerturbation) {
  const Shape& s = test_shape();
  const ua::ClosestPoints tree(s.V);
  // The same points displaced by about 6 degrees and 5 % of the length.
  ua::RigidTransform start;
  start.R = Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
  start.t << 0.15, -0.1, 0.05;
  const ua::IcpResult r = ua::icp(s.V, tree, start);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 100);
  EXPECT_LT(r.mean_distance, 1e-9);
  EXPECT_LT((r.transform.R - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_LT(r.transform.t.norm(), 1e-9);

  // A different sampling of the surface (every other vertex, slightly noisy) still converges to
  // the identity up to the noise.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  Eigen::MatrixXd half(s.V.rows() / 2, 3);
  for (Eigen::Index i = 0; i < half.rows(); ++i)
    for (int k = 0; k < 3; ++k) half(i, k) = s.V(2 * i, k) + noise(rng);
  const ua::IcpResult h = ua::icp(half, tree, start);
  EXPECT_TRUE(h.converged);
  EXPECT_LT(h.mean_distance, 0.01);
  EXPECT_LT(Eigen::AngleAxisd(h.transform.R).angle(), 0.01);
  EXPECT_LT(h.transform.t.norm(), 0.01);
  EXPECT_LT(h.mean_distance, ua::mean_closest_distance(half, tree, start));
}

TEST(AlignRigidly, RecoversRandomRigidMotionsExactly) {
  const Shape& s = test_shape();
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::Matrix3d R = random_rotation(rng);
    const Eigen::RowVector3d t(u(rng), u(rng), u(rng));
    const Eigen::MatrixXd W = moved(s.V, R, t);
    // Source = the moved copy, target = the original: the answer is the inverse motion.
    const ua::RigidAlignmentResult r =
        trial % 2 ? ua::align_rigidly(W, s.V) : ua::align_rigidly(W, s.F, s.V, s.F);
    EXPECT_LT(max_error(r.transform.apply(W), s.V), 1e-8) << "trial " << trial;
    EXPECT_LT((r.transform.R - R.transpose()).norm(), 1e-9);
    EXPECT_NEAR(r.transform.R.determinant(), 1.0, 1e-12);
    EXPECT_LT(r.mean_distance, 1e-9);
    EXPECT_LT(r.symmetric_mean_distance, 1e-9);
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.hypothesis_scores.size(), 24u);
  }
}

TEST(AlignRigidly, RecoversAxisFlips) {
  // Half turns about each principal axis flip the signs of the other two axes: exactly the
  // ambiguity a single PCA frame cannot resolve.
  const Shape& s = test_shape();
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
    const Eigen::RowVector3d t(0.5, -2.0, 1.0);
    const Eigen::MatrixXd W = moved(s.V, R, t);
    const ua::PcaAlignment pca = ua::pca_align(W, s.F, s.V, s.F);
    EXPECT_LT(max_error(pca.transform.apply(W), s.V), 1e-8) << "PCA alone, axis " << axis;
    const ua::RigidAlignmentResult r = ua::align_rigidly(W, s.V);
    EXPECT_LT(max_error(r.transform.apply(W), s.V), 1e-8) << "axis " << axis;
    // The wrong hypotheses are clearly worse.
    int clearly_worse = 0;
    for (size_t h = 0; h < r.hypothesis_scores.size(); ++h)
      if (static_cast<int>(h) != r.hypothesis && r.hypothesis_scores[h] > 0.05) ++clearly_worse;
    EXPECT_EQ(clearly_worse, 23);
  }
}

TEST(AlignRigidly, ReflectionsOnlyWhenAllowed) {
  const Shape& s = test_shape();
  Eigen::MatrixXd mirror = s.V;
  mirror.col(1) *= -1.0;
  const ua::RigidAlignmentResult proper = ua::align_rigidly(mirror, s.V);
  EXPECT_NEAR(proper.transform.R.determinant(), 1.0, 1e-12);
  EXPECT_GT(proper.mean_distance, 0.01);  // a chiral shape: no rotation matches its mirror image

  ua::RigidAlignmentOptions o;
  o.pca.allow_reflections = true;
  const ua::RigidAlignmentResult any = ua::align_rigidly(mirror, s.V, o);
  EXPECT_NEAR(any.transform.R.determinant(), -1.0, 1e-12);
  EXPECT_LT(max_error(any.transform.apply(mirror), s.V), 1e-8);
  EXPECT_EQ(any.hypothesis_scores.size(), 48u);
  EXPECT_GE(any.hypothesis, 24);
}

TEST(AlignRigidly, NormalizesScaleOnRequest) {
  const Shape& s = test_shape();
  std::mt19937 rng(5);
  const Eigen::Matrix3d R = random_rotation(rng);
  const Eigen::MatrixXd W = moved(0.4 * s.V, R, Eigen::RowVector3d(1, 2, 3));
  ua::RigidAlignmentOptions o;
  o.pca.normalize_scale = true;
  const ua::RigidAlignmentResult r = ua::align_rigidly(W, s.F, s.V, s.F, o);
  EXPECT_NEAR(r.transform.scale, 2.5, 1e-9);
  EXPECT_LT(max_error(r.transform.apply(W), s.V), 1e-8);
  // Without it the scale stays 1 and the fit is poor.
  const ua::RigidAlignmentResult plain = ua::align_rigidly(W, s.V);
  EXPECT_EQ(plain.transform.scale, 1.0);
  EXPECT_GT(plain.mean_distance, 0.1);
}

TEST(AlignRigidly, TransformInverseRoundTrips) {
  std::mt19937 rng(6);
  ua::RigidTransform T;
  T.R = random_rotation(rng);
  T.t << 1, -2, 3;
  T.scale = 1.7;
  std::srand(1);  // Eigen's Random draws from std::rand: the same points whatever ran before
  const Eigen::MatrixXd P = Eigen::MatrixXd::Random(20, 3);
  EXPECT_LT(max_error(T.inverse().apply(T.apply(P)), P), 1e-12);
}
