#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "unfold/align/rigid_alignment.hpp"
#include "unfold/metrics/surface_measures.hpp"

TEST(RigidAlignment, RecoversARotationAndTranslation) {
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
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(40, 3);
  Eigen::MatrixXd B = A;
  B.col(0) *= -1;  // a mirror image: the best rotation cannot match it exactly
  Eigen::Matrix3d R;
  Eigen::RowVector3d t;
  unfold::align::best_rigid_transform(A, B, R, t);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_GT(unfold::align::aligned_rms_distance(A, B), 1e-3);
}
