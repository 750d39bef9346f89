#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "test_helpers.hpp"
#include "unfold/tet/boundary_faces.hpp"

using unfold::tet::boundary_faces;
using unfold::tet::same_oriented_triangles;

namespace {
// Every face of F faces away from the tet it bounds: its normal points from the tet's centroid.
void expect_outward(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T, const Eigen::MatrixXi& F) {
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    bool found = false;
    for (Eigen::Index t = 0; t < T.rows() && !found; ++t) {
      int shared = 0;
      for (int k = 0; k < 3; ++k) shared += (T.row(t).array() == F(f, k)).any();
      if (shared < 3) continue;
      found = true;
      const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (int k = 0; k < 4; ++k) centroid += V.row(T(t, k)).transpose() / 4;
      EXPECT_GT((b - a).cross(c - a).dot((a + b + c) / 3 - centroid), 0) << "face " << f;
    }
    EXPECT_TRUE(found) << "face " << f << " bounds no tet";
  }
}
}  // namespace

TEST(BoundaryFaces, TwoTetsSharingAFaceHaveSixOutwardFaces) {
  Eigen::MatrixXd V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1;
  Eigen::MatrixXi T(2, 4);
  T << 0, 1, 2, 3, 0, 2, 1, 4;  // both positively oriented, sharing (0, 1, 2)
  const Eigen::MatrixXi F = boundary_faces(T);
  EXPECT_EQ(F.rows(), 6);
  for (Eigen::Index f = 0; f < F.rows(); ++f)  // the shared face is inside
    EXPECT_FALSE((F.row(f).array() != 3).all() && (F.row(f).array() != 4).all()) << F.row(f);
  expect_outward(V, T, F);
}

TEST(BoundaryFaces, CubeMeshBoundaryIsItsSurface) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  unfold::testing::cube_tet_mesh(3, 0.0, V, T);
  const Eigen::MatrixXi F = boundary_faces(T);
  EXPECT_EQ(F.rows(), 6 * 3 * 3 * 2);  // 3 x 3 squares per side, two triangles each
  expect_outward(V, T, F);
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  for (Eigen::Index f = 0; f < F.rows(); ++f)  // every corner on the cube's surface
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector3d p = V.row(F(f, k));
      EXPECT_TRUE(((p - lo).array().abs() < 1e-12).any() || ((p - hi).array().abs() < 1e-12).any()) << p;
    }
}

TEST(BoundaryFaces, SameOrientedTrianglesIgnoresOrderAndRotationButNotFlips) {
  Eigen::MatrixXi A(2, 3), B(2, 3), C(2, 3), D(1, 3);
  A << 0, 1, 2, 3, 4, 5;
  B << 5, 3, 4, 1, 2, 0;  // other order, rotated corners
  C << 0, 2, 1, 3, 4, 5;  // first triangle flipped
  D << 0, 1, 2;
  EXPECT_TRUE(same_oriented_triangles(A, B));
  EXPECT_FALSE(same_oriented_triangles(A, C));
  EXPECT_FALSE(same_oriented_triangles(A, D));
}
