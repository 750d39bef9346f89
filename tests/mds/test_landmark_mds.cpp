#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "mds/mds_test_util.hpp"
#include "unfold/common/error.hpp"
#include "unfold/mds/classical_mds.hpp"
#include "unfold/mds/landmark_mds.hpp"

using namespace unfold::mds;
using namespace unfold::mds_test;

namespace {
// Rows `ids` of P.
Eigen::MatrixXd rows_of(const Eigen::MatrixXd& P, const std::vector<int>& ids) {
  Eigen::MatrixXd R(ids.size(), P.cols());
  for (size_t k = 0; k < ids.size(); ++k) R.row(k) = P.row(ids[k]);
  return R;
}
}  // namespace

TEST(MdsLandmark, PlacesNonLandmarkPointsExactlyForEuclideanInput) {
  const Eigen::MatrixXd P = random_points(500, 3, 31);
  const std::vector<int> ids = {17, 3, 250, 499, 120, 77, 401, 8, 333, 64, 199, 290};
  const Eigen::MatrixXd DL = euclidean_distances(rows_of(P, ids), P);  // 12 x 500
  const Eigen::MatrixXd X = landmark_mds(DL, ids, 3);
  ASSERT_EQ(X.rows(), 500);
  ASSERT_EQ(X.cols(), 3);
  EXPECT_LT(procrustes_rms(P, X), 1e-10);
  EXPECT_LT((euclidean_distances(X, X) - euclidean_distances(P, P)).cwiseAbs().maxCoeff(), 1e-9);
  // Landmarks are exactly their classical MDS coordinates.
  const Eigen::MatrixXd Y = classical_mds(euclidean_distances(rows_of(P, ids), rows_of(P, ids)), 3);
  EXPECT_LT((rows_of(X, ids) - Y).cwiseAbs().maxCoeff(), 1e-12);
}

// All 40 points are landmarks, and point 40 (not a landmark) has exactly landmark 7's distances:
// the placement formula must put it on landmark 7's classical MDS coordinates, also for distances
// that are not Euclidean. (The landmarks' own rows are set to their classical coordinates, so
// comparing those alone would compare classical MDS with itself.)
TEST(MdsLandmark, APointWithALandmarksDistancesLandsOnItsClassicalCoordinates) {
  const Eigen::MatrixXd P = random_points(40, 3, 2);
  Eigen::MatrixXd D = euclidean_distances(P, P) + 0.05 * random_points(40, 40, 3).cwiseAbs();  // not Euclidean
  D = 0.5 * (D + D.transpose()).eval();
  D.diagonal().setZero();
  std::vector<int> ids(40);
  for (int i = 0; i < 40; ++i) ids[i] = i;
  Eigen::MatrixXd DL(40, 41);
  DL.leftCols(40) = D;
  DL.col(40) = D.col(7);
  const Eigen::MatrixXd X = landmark_mds(DL, ids, 3);
  const Eigen::MatrixXd Y = classical_mds(D, 3);
  EXPECT_LT((X.topRows(40) - Y).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((X.row(40) - Y.row(7)).cwiseAbs().maxCoeff(), 1e-9 * Y.cwiseAbs().maxCoeff());
  EXPECT_GT(Y.row(7).norm(), 0.1);
}

TEST(MdsLandmark, TriangulationFromAnyEmbeddingIsExactForEuclideanInput) {
  const Eigen::MatrixXd P = random_points(300, 3, 41);
  const std::vector<int> ids = {5, 10, 15, 20, 25, 30, 35};
  // The landmarks in some rigidly moved frame: the others must follow in that same frame.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::MatrixXd Q = (P * R.transpose()).rowwise() + Eigen::RowVector3d(4, -2, 9);
  const Eigen::MatrixXd X = triangulate_from_landmarks(rows_of(Q, ids), euclidean_distances(rows_of(P, ids), P));
  EXPECT_LT((X - Q).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(MdsLandmark, PlanarLandmarksGiveZeroThirdCoordinate) {
  Eigen::MatrixXd P = random_points(50, 3, 6);
  P.col(2).setZero();
  const std::vector<int> ids = {0, 1, 2, 3, 4, 5};
  const Eigen::MatrixXd X = landmark_mds(euclidean_distances(rows_of(P, ids), P), ids, 3);
  EXPECT_TRUE(X.allFinite());
  EXPECT_LT(procrustes_rms(P, X), 1e-10);
  EXPECT_LT(X.col(2).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(MdsLandmark, RejectsBadInput) {
  const Eigen::MatrixXd P = random_points(10, 3, 1);
  const Eigen::MatrixXd DL = euclidean_distances(P.topRows(3), P);
  EXPECT_THROW(landmark_mds(DL, {0, 1}), unfold::Error);
  EXPECT_THROW(landmark_mds(DL, {0, 1, 1}), unfold::Error);
  EXPECT_THROW(landmark_mds(DL, {0, 1, 10}), unfold::Error);
  Eigen::MatrixXd bad = DL;
  bad(0, 5) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(landmark_mds(bad, {0, 1, 2}), unfold::Error);
  EXPECT_THROW(triangulate_from_landmarks(P.topRows(2), DL), unfold::Error);
}
