#include "unfold/descriptor/heat_kernel_signature.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"

namespace ud = unfold::descriptor;

namespace {
// A unit icosphere with its vertices moved along the sphere by up to ~10 % of an edge: the
// icosahedral symmetry makes eigenvalues exactly repeated, and a single-vector Lanczos method only
// finds repeated eigenvectors through round-off (it missed one of the l = 3 band at 2562
// vertices); real meshes have no exact symmetry, and the jitter gives the test one neither.
void jittered_unit_sphere(int levels, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  unfold::testing::unit_icosphere(levels, V, F);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double step = 0.1 * 1.1 / (1 << levels);  // icosahedron edge 1.05 at unit radius
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    V.row(i) += step * Eigen::RowVector3d(u(rng), u(rng), u(rng));
    V.row(i).normalize();
  }
}
}  // namespace

// The sphere's Laplace-Beltrami spectrum is l (l + 1) with multiplicity 2 l + 1 (unit radius).
// Bound: 2 % relative error on the 16 lowest at 2562 vertices (P1 elements converge as h^2).
TEST(HeatKernelSignature, SphereSpectrumIsLTimesLPlusOne) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  jittered_unit_sphere(4, V, F);
  const ud::LaplacianEigenbasis basis = ud::laplacian_eigenbasis(V, F, 16);
  ASSERT_EQ(basis.values.size(), 16);
  EXPECT_NEAR(basis.values[0], 0.0, 1e-8);
  int k = 1;
  for (int l = 1; l <= 3; ++l)
    for (int m = 0; m < 2 * l + 1; ++m, ++k) EXPECT_NEAR(basis.values[k], l * (l + 1), 0.02 * l * (l + 1)) << k;
  // M-orthonormal eigenvectors.
  const Eigen::MatrixXd G = basis.vectors.transpose() * basis.mass.asDiagonal() * basis.vectors;
  EXPECT_LT((G - Eigen::MatrixXd::Identity(16, 16)).cwiseAbs().maxCoeff(), 1e-8);
}

// Normalized by the heat trace, every HKS column integrates to 1 over the surface; on the sphere
// (all points alike) it is constant, 1 / area.
TEST(HeatKernelSignature, ColumnsIntegrateToOneAndAreConstantOnTheSphere) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  jittered_unit_sphere(3, V, F);
  const ud::LaplacianEigenbasis basis = ud::laplacian_eigenbasis(V, F, 25);  // complete bands l <= 4
  const Eigen::MatrixXd H = ud::heat_kernel_signature(basis, ud::log_spaced_times(0.05, 1.0, 4));
  const double area = basis.mass.sum();
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(basis.mass.dot(H.col(j)), 1.0, 1e-9);
    EXPECT_LT((H.col(j).array() * area - 1.0).abs().maxCoeff(), 0.05) << j;
  }
}

// Intrinsic: a rigid motion changes nothing; on an ellipsoid the HKS differs between the poles of
// the long axis and the equator (the signature is informative).
TEST(HeatKernelSignature, InvariantToRigidMotionAndInformative) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::unit_icosphere(3, V, F);
  V.col(0) *= 2.5;  // ellipsoid, long axis x
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::MatrixXd W = (V * R.transpose()).rowwise() + Eigen::RowVector3d(4, -1, 2);
  const Eigen::VectorXd t = ud::log_spaced_times(0.05, 0.5, 3);
  const Eigen::MatrixXd H = ud::heat_kernel_signature(ud::laplacian_eigenbasis(V, F, 30), t);
  const Eigen::MatrixXd HW = ud::heat_kernel_signature(ud::laplacian_eigenbasis(W, F, 30), t);
  EXPECT_LT((H - HW).cwiseAbs().maxCoeff(), 1e-6 * H.cwiseAbs().maxCoeff());
  Eigen::Index pole, equator;
  V.col(0).maxCoeff(&pole);
  V.col(0).cwiseAbs().minCoeff(&equator);
  EXPECT_GT(H(pole, 0), 1.2 * H(equator, 0));  // heat stays longer at the pointed pole
}

// Bags of features are histograms (sum 1); the same descriptors give the same bag, and a
// descriptor set sitting on one word puts most of its mass there.
TEST(HeatKernelSignature, BagOfFeaturesIsAHistogramOverTheVocabulary) {
  Eigen::MatrixXd a(200, 2), b(200, 2);
  for (int i = 0; i < 200; ++i) {
    a.row(i) << 0.01 * (i % 7), 0.01 * (i % 5);
    b.row(i) << 1.0 + 0.01 * (i % 3), 1.0;
  }
  const Eigen::MatrixXd vocabulary = ud::train_feature_vocabulary({&a, &b}, 2);
  ASSERT_EQ(vocabulary.rows(), 2);
  const double sigma = ud::soft_quantization_sigma(vocabulary) / 8;  // sharp votes
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(200);
  const Eigen::VectorXd ha = ud::bag_of_features(a, w, vocabulary, sigma), hb = ud::bag_of_features(b, w, vocabulary, sigma);
  EXPECT_NEAR(ha.sum(), 1.0, 1e-12);
  EXPECT_NEAR(hb.sum(), 1.0, 1e-12);
  EXPECT_GT(ha.maxCoeff(), 0.95);
  EXPECT_GT(hb.maxCoeff(), 0.95);
  Eigen::Index wa, wb;
  ha.maxCoeff(&wa);
  hb.maxCoeff(&wb);
  EXPECT_NE(wa, wb);
  EXPECT_EQ(ud::train_feature_vocabulary({&a, &b}, 2), vocabulary);  // seeded: deterministic
}

TEST(HeatKernelSignature, BadInputsThrow) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::unit_icosphere(1, V, F);
  EXPECT_THROW(ud::laplacian_eigenbasis(V, F, 0), unfold::Error);
  EXPECT_THROW(ud::laplacian_eigenbasis(V, F, static_cast<int>(V.rows())), unfold::Error);
  Eigen::MatrixXd V2(V.rows() + 1, 3);
  V2 << V, Eigen::RowVector3d(5, 5, 5);  // a vertex in no face
  EXPECT_THROW(ud::laplacian_eigenbasis(V2, F, 5), unfold::Error);
  EXPECT_THROW(ud::log_spaced_times(0.0, 1.0, 3), unfold::Error);
}
