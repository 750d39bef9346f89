// Correspondence cost (Eq. 10): invariant to rigid motion, mirroring and scale; small for the same
// shape, large for a different one.
#include <gtest/gtest.h>

#include <random>

#include "align/align_test_shapes.hpp"
#include "unfold/common/error.hpp"
#include "unfold/retrieval/correspondence_cost.hpp"

namespace {

using unfold::retrieval::correspondence_cost;
using unfold::retrieval::correspondence_cost_matrix;
using unfold::retrieval::correspondence_samples;
using unfold::retrieval::CorrespondenceCostOptions;
namespace shapes = unfold::testing::align;

TEST(CorrespondenceCost, SamplesAreCentredUnitRmsAndSeeded) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  shapes::bumpy_ellipsoid(3, V, F);
  const Eigen::MatrixXd P = correspondence_samples(V, F);
  ASSERT_EQ(P.rows(), 500);
  EXPECT_LT(P.colwise().mean().norm(), 1e-12);
  EXPECT_NEAR(std::sqrt(P.squaredNorm() / P.rows()), 1.0, 1e-12);
  EXPECT_EQ(P, correspondence_samples(V, F));
  CorrespondenceCostOptions other;
  other.seed = 7;
  EXPECT_NE(P, correspondence_samples(V, F, other));
}

TEST(CorrespondenceCost, InvariantToMotionMirrorAndScale) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  shapes::bumpy_ellipsoid(3, V, F);
  std::mt19937 rng(3);
  Eigen::Matrix3d R = shapes::random_rotation(rng);
  R.col(0) *= -1;  // a mirror image
  const Eigen::MatrixXd W = ((2.5 * V * R.transpose()).rowwise() + Eigen::RowVector3d(4, -1, 7)).eval();
  // Area sampling picks the same triangles and barycentric points on a similar copy, so the two
  // sample sets differ by a similarity transform only and the cost is that of the alignment.
  const double same = correspondence_cost(correspondence_samples(V, F), correspondence_samples(W, F));
  EXPECT_LT(same, 1e-6);
  // A different sampling of the same shape: about the sampling's spacing, still far below the cost
  // to another shape.
  CorrespondenceCostOptions reseeded;
  reseeded.seed = 11;
  const double resampled = correspondence_cost(correspondence_samples(V, F), correspondence_samples(W, F, reseeded));
  Eigen::MatrixXd S;
  Eigen::MatrixXi FS;
  shapes::icosphere(3, S, FS);
  const double different = correspondence_cost(correspondence_samples(V, F), correspondence_samples(S, FS));
  EXPECT_LT(resampled, 0.15);
  EXPECT_GT(different, 2 * resampled);
}

TEST(CorrespondenceCost, MatrixIsSymmetricWithZeroDiagonal) {
  Eigen::MatrixXd V, S;
  Eigen::MatrixXi F, FS;
  shapes::bumpy_ellipsoid(2, V, F);
  shapes::icosphere(2, S, FS);
  const std::vector<Eigen::MatrixXd> samples = {correspondence_samples(V, F), correspondence_samples(S, FS),
                                                correspondence_samples(V * 3.0, F)};
  std::int64_t last_done = -1;
  const Eigen::MatrixXf D = correspondence_cost_matrix(samples, {}, [&](std::int64_t done, std::int64_t total) {
    EXPECT_EQ(total, 3);
    EXPECT_GE(done, last_done);
    last_done = done;
  });
  EXPECT_EQ(last_done, 3);
  EXPECT_EQ(D, D.transpose());
  EXPECT_EQ(D.diagonal(), Eigen::VectorXf::Zero(3));
  EXPECT_LT(D(0, 2), 1e-5f);
  EXPECT_GT(D(0, 1), 10 * D(0, 2));
}

TEST(CorrespondenceCost, RejectsBadSurfaces) {
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(3, 3);
  Eigen::MatrixXi F(1, 3);
  F << 0, 1, 2;
  EXPECT_THROW(correspondence_samples(V, F), unfold::Error);
  V(1, 0) = std::nan("");
  EXPECT_THROW(correspondence_samples(V, F), unfold::Error);
  EXPECT_THROW(correspondence_samples(V, Eigen::MatrixXi(0, 3)), unfold::Error);
}

}  // namespace
