#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "mds/mds_test_util.hpp"
#include "unfold/common/error.hpp"
#include "unfold/mds/classical_mds.hpp"

using unfold::mds::classical_mds;
using namespace unfold::mds_test;

TEST(MdsClassical, RecoversRandomPointSetUpToRigidMotion) {
  const Eigen::MatrixXd P = random_points(60, 3, 11);
  const Eigen::MatrixXd D = euclidean_distances(P, P);
  const Eigen::MatrixXd X = classical_mds(D, 3);
  ASSERT_EQ(X.rows(), 60);
  ASSERT_EQ(X.cols(), 3);
  EXPECT_LT(procrustes_rms(P, X), 1e-10);
  EXPECT_LT((euclidean_distances(X, X) - D).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT(X.colwise().mean().norm(), 1e-12);
  // Principal axes: variances descending, axes uncorrelated.
  const Eigen::Matrix3d C = X.transpose() * X;
  EXPECT_GE(C(0, 0), C(1, 1));
  EXPECT_GE(C(1, 1), C(2, 2));
  EXPECT_LT(std::abs(C(0, 1)) + std::abs(C(0, 2)) + std::abs(C(1, 2)), 1e-9);
}

// Non-Euclidean distances (L1 in R^3, as geodesics are not Euclidean either): the top eigenpairs
// that classical_mds finds by Lanczos are the dense solver's, up to each column's sign.
TEST(MdsClassical, TopEigenpairsAgreeWithTheDenseSolver) {
  const int k = 400;
  const Eigen::MatrixXd P = random_points(k, 3, 7);
  Eigen::MatrixXd D(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) D(i, j) = (P.row(i) - P.row(j)).cwiseAbs().sum();
  const Eigen::MatrixXd X = classical_mds(D, 3);
  const Eigen::MatrixXd J = Eigen::MatrixXd::Identity(k, k) - Eigen::MatrixXd::Constant(k, k, 1.0 / k);
  const Eigen::MatrixXd B = -0.5 * J * D.array().square().matrix() * J;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(B);
  for (int c = 0; c < 3; ++c) {
    const double lambda = eig.eigenvalues()[k - 1 - c];
    ASSERT_GT(lambda, 0);
    const Eigen::VectorXd reference = std::sqrt(lambda) * eig.eigenvectors().col(k - 1 - c);
    const double sign = reference.dot(X.col(c)) < 0 ? -1.0 : 1.0;
    EXPECT_LT((sign * X.col(c) - reference).norm(), 1e-8 * reference.norm()) << "column " << c;
  }
}

// Points spread evenly over a sphere: the top three eigenvalues are nearly equal, which a single
// Lanczos sequence can get wrong (two of them and a lower one); and points in a plane, where the
// third is 0. Both through the Lanczos path (more than 40 points), both exact up to a rigid motion.
TEST(MdsClassical, RepeatedAndZeroEigenvaluesAreFound) {
  const int k = 300;
  Eigen::MatrixXd S(k, 3);
  for (int i = 0; i < k; ++i) {  // a Fibonacci sphere
    const double z = 1.0 - 2.0 * (i + 0.5) / k, r = std::sqrt(1.0 - z * z), phi = 2.399963229728653 * i;
    S.row(i) << r * std::cos(phi), r * std::sin(phi), z;
  }
  const Eigen::MatrixXd X = classical_mds(euclidean_distances(S, S), 3);
  EXPECT_LT(procrustes_rms(S, X), 1e-8);
  Eigen::MatrixXd P = random_points(120, 3, 9);
  P.col(2).setZero();
  const Eigen::MatrixXd Y = classical_mds(euclidean_distances(P, P), 3);
  EXPECT_LT(procrustes_rms(P, Y), 1e-8);
  EXPECT_LT(Y.col(2).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(MdsClassical, PlanarInputHasZeroThirdCoordinateAndSignConvention) {
  Eigen::MatrixXd P = random_points(30, 3, 5);
  P.col(2).setZero();
  const Eigen::MatrixXd X = classical_mds(euclidean_distances(P, P), 3);
  EXPECT_LT(procrustes_rms(P, X), 1e-10);
  EXPECT_LT(X.col(2).cwiseAbs().maxCoeff(), 1e-6);
  for (int c = 0; c < 2; ++c) {
    Eigen::Index i;
    X.col(c).cwiseAbs().maxCoeff(&i);
    EXPECT_GT(X(i, c), 0);
  }
}

TEST(MdsClassical, SymmetrizesAndHandlesTinyInputs) {
  const Eigen::MatrixXd P = random_points(10, 2, 3);
  Eigen::MatrixXd D = euclidean_distances(P, P);
  Eigen::MatrixXd skew = D;
  skew(1, 4) += 0.01;
  skew(4, 1) -= 0.01;
  EXPECT_LT((classical_mds(skew, 2) - classical_mds(D, 2)).norm(), 1e-9);
  // Two points at distance 2: +-1 on the first axis.
  Eigen::MatrixXd D2(2, 2);
  D2 << 0, 2, 2, 0;
  const Eigen::MatrixXd X2 = classical_mds(D2, 3);
  EXPECT_NEAR(std::abs(X2(0, 0) - X2(1, 0)), 2.0, 1e-12);
  EXPECT_EQ(X2.col(1).norm(), 0.0);
  EXPECT_EQ(classical_mds(Eigen::MatrixXd::Zero(1, 1), 3).norm(), 0.0);
}

TEST(MdsClassical, RejectsBadInput) {
  EXPECT_THROW(classical_mds(Eigen::MatrixXd::Zero(3, 4)), unfold::Error);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(3, 3);
  D(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(classical_mds(D), unfold::Error);
  EXPECT_THROW(classical_mds(Eigen::MatrixXd::Zero(3, 3), 0), unfold::Error);
}
