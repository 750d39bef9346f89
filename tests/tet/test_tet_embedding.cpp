#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <limits>

#include "unfold/common/error.hpp"
#include "unfold/tet/tet_embedding.hpp"

namespace {

// The unit cube split into 6 positively oriented tets around its diagonal 0-6.
void cube_tets(Eigen::MatrixXd& V, Eigen::MatrixXi& T) {
  V.resize(8, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  T.resize(6, 4);
  T << 0, 1, 2, 6, 0, 2, 3, 6, 0, 3, 7, 6, 0, 7, 4, 6, 0, 4, 5, 6, 0, 5, 1, 6;
  for (int t = 0; t < 6; ++t) {
    Eigen::Matrix3d M;
    for (int k = 0; k < 3; ++k) M.col(k) = (V.row(T(t, k + 1)) - V.row(T(t, 0))).transpose();
    if (M.determinant() < 0) std::swap(T(t, 1), T(t, 2));
  }
}

}  // namespace

TEST(TetEmbedding, InsidePointsGetTheirTetAndAnAffineMapCarriesEveryPointExactly) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  cube_tets(V, T);
  Eigen::MatrixXd P(5, 3);
  P << 0.5, 0.5, 0.5, 0.1, 0.2, 0.3, 0.9, 0.05, 0.7, 1.3, 0.5, 0.5,  // the last two lie outside
      -0.2, -0.1, 0.4;
  const auto embedding = unfold::tet::embed_in_tets(V, T, P);
  EXPECT_EQ(embedding.outside, 2);
  for (int q = 0; q < 3; ++q) EXPECT_GE(embedding.barycentric.row(q).minCoeff(), -1e-12) << q;
  for (int q = 0; q < 5; ++q) EXPECT_NEAR(embedding.barycentric.row(q).sum(), 1.0, 1e-12);
  // Barycentric coordinates reproduce the points, and any affine map (extrapolated outside).
  Eigen::Matrix3d A;
  A << 0.2, -1.1, 0.4, 0.9, 0.3, 0.0, -0.5, 0.2, 1.7;
  const Eigen::RowVector3d b(3.0, -2.0, 0.5);
  const Eigen::MatrixXd X = (V * A.transpose()).rowwise() + b;
  EXPECT_LT((unfold::tet::map_embedded_points(embedding, T, V) - P).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::MatrixXd expected = (P * A.transpose()).rowwise() + b;
  EXPECT_LT((unfold::tet::map_embedded_points(embedding, T, X) - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(TetEmbedding, AnEmptyTetMeshIsAnError) {
  EXPECT_THROW(unfold::tet::embed_in_tets(Eigen::MatrixXd::Zero(4, 3), Eigen::MatrixXi(0, 4), Eigen::MatrixXd::Zero(1, 3)),
               unfold::Error);
}

TEST(TetEmbedding, NonFinitePointsAreAnError) {
  // A NaN point has no nearest vertex: it must be refused, not looked up at index -1.
  Eigen::MatrixXd V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixXi T(1, 4);
  T << 0, 1, 2, 3;
  Eigen::MatrixXd P = Eigen::MatrixXd::Constant(1, 3, 0.1);
  P(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(unfold::tet::embed_in_tets(V, T, P), unfold::Error);
  // Tet indices outside V, and positions X without a row per vertex, are errors too (they wrote
  // and read out of bounds).
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Constant(1, 3, 0.1);
  Eigen::MatrixXi bad = T;
  bad(0, 3) = 4;
  EXPECT_THROW(unfold::tet::embed_in_tets(V, bad, Q), unfold::Error);
  const unfold::tet::TetEmbedding e = unfold::tet::embed_in_tets(V, T, Q);
  EXPECT_THROW(unfold::tet::map_embedded_points(e, T, V.topRows(3)), unfold::Error);
  EXPECT_LT((unfold::tet::map_embedded_points(e, T, V) - Q).norm(), 1e-12);
}
