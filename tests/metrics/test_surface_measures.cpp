#include <gtest/gtest.h>

#include <cstdlib>

#include <Eigen/Geometry>

#include "unfold/align/rigid_alignment.hpp"
#include "unfold/common/error.hpp"
#include "unfold/metrics/surface_measures.hpp"

TEST(RigidAlignment, RecoversARotationAndTranslation) {
  std::srand(1);  // Eigen's Random draws from std::rand: the same points whatever ran before
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(50, 3);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::RowVector3d t(0.3, -2, 5);
  const Eigen::MatrixXd B = (A * R.transpose()).rowwise() + t;
  Eigen::Matrix3d R_found;
  Eigen::RowVector3d t_found;
  unfold::align::best_rigid_transform(A, B, R_found, t_found);
  EXPECT_LT((R_found - R).norm(), 1e-10);
  EXPECT_LT((t_found - t).norm(), 1e-10);
  EXPECT_LT(unfold::align::aligned_rms_distance(A, B), 1e-10);
}

TEST(RigidAlignment, NeverReflects) {
  std::srand(2);  // Eigen's Random draws from std::rand: the same points whatever ran before
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(40, 3);
  Eigen::MatrixXd B = A;
  B.col(0) *= -1;  // a mirror image: the best rotation cannot match it exactly
  Eigen::Matrix3d R;
  Eigen::RowVector3d t;
  unfold::align::best_rigid_transform(A, B, R, t);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_GT(unfold::align::aligned_rms_distance(A, B), 1e-3);
}

// A mirror image is far from the shape under proper motions but at distance 0 when reflections
// are allowed; a proper motion is at distance 0 either way.
TEST(SurfaceMeasures, PoseDistanceWithAndWithoutReflections) {
  Eigen::MatrixXd V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 1, 1, 1;  // chiral: no mirror symmetry
  Eigen::MatrixXi F(4, 3);
  F << 0, 1, 2, 0, 1, 3, 0, 2, 3, 1, 2, 4;
  Eigen::MatrixXd mirror = V;
  mirror.col(0) = -mirror.col(0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::MatrixXd moved = (mirror * R.transpose()).rowwise() + Eigen::RowVector3d(3, -1, 2);
  EXPECT_GT(unfold::metrics::pose_distance(V, moved, F), 0.1);
  EXPECT_NEAR(unfold::metrics::pose_distance(V, moved, F, true), 0.0, 1e-9);
  const Eigen::MatrixXd rotated = V * R.transpose();
  EXPECT_NEAR(unfold::metrics::pose_distance(V, rotated, F), 0.0, 1e-9);
  EXPECT_NEAR(unfold::metrics::pose_distance(V, rotated, F, true), 0.0, 1e-9);
  // Indices outside V, and a surface without area, are errors (they read out of bounds, and the
  // distance came out infinite).
  Eigen::MatrixXi bad = F;
  bad(3, 2) = 5;
  EXPECT_THROW(unfold::metrics::surface_area(V, bad), unfold::Error);
  EXPECT_THROW(unfold::metrics::pose_distance(V, rotated, bad), unfold::Error);
  EXPECT_THROW(unfold::metrics::pose_distance(V, rotated, Eigen::MatrixXi(0, 3)), unfold::Error);
}
