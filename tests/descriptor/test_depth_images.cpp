// Tests of CM-BOF pose normalization and depth rendering (src/unfold/descriptor/depth_images):
// analytic depth of a sphere, no cracks, camera orientation, pose invariance, determinism, errors.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/descriptor/depth_images.hpp"
#include "unfold/descriptor/view_sphere.hpp"
#include "unfold/example/articulated_shape.hpp"

using namespace unfold::descriptor;

namespace {

double pixel_centre(int i, int size) { return -1.0 + (2.0 * i + 1.0) / size; }

/// An axis-aligned ellipsoid with semi-axes (a, b, c), from the unit icosphere.
void ellipsoid(int level, double a, double b, double c, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  unfold::testing::unit_icosphere(level, V, F);
  V.col(0) *= a;
  V.col(1) *= b;
  V.col(2) *= c;
}

/// The built-in articulated example with about `vertices` vertices (faces in F), pose-normalized.
Eigen::MatrixXd normalized_example(int vertices, Eigen::MatrixXi& F) {
  Eigen::MatrixXd V;
  unfold::example::ArticulatedShapeOptions o;
  o.target_vertices = vertices;
  unfold::example::articulated_shape(o, V, F);
  return normalize_pose(V, F);
}

}  // namespace

TEST(DepthImages, SphereMatchesAnalyticDepth) {
  // Icosphere level 5 (20480 faces) inscribed in the unit sphere: its faces lie at most about
  // 2e-4 inside the sphere, so inside radius 0.9 the depth (1 + z) / 2 is within 1e-3 of
  // (1 + sqrt(1 - r^2)) / 2 (1/2 of the sagitta divided by z >= 0.43, plus float rounding).
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::unit_icosphere(5, V, F);
  const int size = 128;
  const auto images = render_depth_images(V, F, cmbof_viewpoints(), size);
  ASSERT_EQ(images.size(), 66u);
  double worst = 0.0;
  for (const DepthImage& im : images) {
    ASSERT_EQ(im.size, size);
    ASSERT_EQ(im.depth.size(), static_cast<std::size_t>(size * size));
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const double px = pixel_centre(x, size), py = -pixel_centre(y, size);
        const double r2 = px * px + py * py;
        const float d = im.at(x, y);
        if (r2 < 0.81) {
          worst = std::max(worst, std::abs(d - 0.5 * (1.0 + std::sqrt(1.0 - r2))));
        } else if (r2 < 0.98) {
          EXPECT_GT(d, 0.5f);  // covered, front half
        } else if (r2 > 1.0) {
          EXPECT_EQ(d, 0.0f);  // background
        }
      }
  }
  std::printf("sphere: largest depth error inside radius 0.9: %.2e\n", worst);
  EXPECT_LT(worst, 1e-3);
}

TEST(DepthImages, FlatGridHasNoCracks) {
  // A 40 x 40 grid of triangles covering [-0.9, 0.9]^2 at z = 0.3, seen from +z: every pixel
  // centre inside the square is covered (exact edge functions), at depth 0.65.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::unit_square_grid(40, V, F, true);
  V.leftCols(2) = (V.leftCols(2).array() * 1.8 - 0.9).matrix();
  V.col(2).setConstant(0.3);
  Eigen::Matrix<double, Eigen::Dynamic, 3> views(1, 3);
  views << 0, 0, 1;
  const int size = 200;
  const DepthImage im = render_depth_images(V, F, views, size)[0];
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double px = pixel_centre(x, size), py = -pixel_centre(y, size);
      if (std::abs(px) < 0.899 && std::abs(py) < 0.899) {
        EXPECT_NEAR(im.at(x, y), 0.65f, 1e-6) << x << " " << y;
      } else if (std::abs(px) > 0.901 || std::abs(py) > 0.901) {
        EXPECT_EQ(im.at(x, y), 0.0f);
      }
    }
}

TEST(DepthImages, CameraOrientation) {
  for (int v = 0; v < 66; ++v) {
    const DepthCamera c = depth_camera(cmbof_viewpoints().row(v).transpose());
    EXPECT_NEAR(c.towards.norm(), 1.0, 1e-12);
    EXPECT_NEAR(c.up.norm(), 1.0, 1e-12);
    EXPECT_NEAR(c.up.dot(c.towards), 0.0, 1e-12);
    EXPECT_NEAR((c.right - (-c.towards).cross(c.up)).norm(), 0.0, 1e-12);
  }
  // Seen from +z (up = +y, right = +x), a small sphere at (0.5, 0.3, 0) is right of and above the
  // centre, and the near side is brighter.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::unit_icosphere(3, V, F);
  V = ((0.2 * V).rowwise() + Eigen::RowVector3d(0.5, 0.3, 0.0)).eval();
  Eigen::Matrix<double, Eigen::Dynamic, 3> views(2, 3);
  views << 0, 0, 1, 0, 0, -1;
  const auto images = render_depth_images(V, F, views, 100);
  const int cx = 75, cy = 35;  // pixel of (0.5, 0.3)
  EXPECT_NEAR(images[0].at(cx, cy), 0.6, 1e-2);
  EXPECT_EQ(images[0].at(25, cy), 0.0f);
  EXPECT_EQ(images[0].at(cx, 65), 0.0f);
  // From -z, up is still +y, right = -x: the sphere is left of the centre.
  EXPECT_NEAR(images[1].at(100 - 1 - cx, cy), 0.6, 1e-2);
  EXPECT_EQ(images[1].at(cx, cy), 0.0f);
}

TEST(DepthImages, NormalizePoseIsInvariant) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  ellipsoid(3, 3.0, 2.0, 1.0, V, F);
  V.col(0) += 0.3 * V.col(1).array().square().matrix();  // break the symmetry a little
  const Eigen::MatrixXd N = normalize_pose(V, F);
  EXPECT_NEAR(N.rowwise().norm().maxCoeff(), 1.0, 1e-12);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::MatrixXd W = ((2.5 * V * R.transpose()).rowwise() + Eigen::RowVector3d(4, -1, 7)).eval();
  const Eigen::MatrixXd M = normalize_pose(W, F);
  // Equal up to the signs of the axes.
  for (int k = 0; k < 3; ++k) {
    const double s = N.col(k).dot(M.col(k)) > 0 ? 1.0 : -1.0;
    EXPECT_LT((N.col(k) - s * M.col(k)).cwiseAbs().maxCoeff(), 1e-9) << k;
  }
  // Variance decreasing along x, y, z.
  const Eigen::Vector3d var = N.colwise().squaredNorm().transpose();
  EXPECT_GT(var(0), var(1));
  EXPECT_GT(var(1), var(2));
}

TEST(DepthImages, DeterministicWhateverTheThreadCount) {
  Eigen::MatrixXi F;
  const Eigen::MatrixXd N = normalized_example(3000, F);
  const auto many = render_depth_images(N, F, cmbof_viewpoints(), 96);
  std::vector<DepthImage> one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = render_depth_images(N, F, cmbof_viewpoints(), 96);
  }
  for (int v = 0; v < 66; ++v) EXPECT_EQ(many[v].depth, one[v].depth) << v;
}

TEST(DepthImages, RejectsBadInput) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::unit_icosphere(1, V, F);
  const Eigen::Matrix<double, 66, 3> P = cmbof_viewpoints();
  EXPECT_THROW(render_depth_images(V, F, P, 4), unfold::Error);
  EXPECT_THROW(render_depth_images(3.0 * V, F, P), unfold::Error);
  Eigen::Matrix<double, Eigen::Dynamic, 3> zero = Eigen::Matrix<double, 1, 3>::Zero();
  EXPECT_THROW(render_depth_images(V, F, zero), unfold::Error);
  Eigen::MatrixXi badF = F;
  badF(0, 0) = 1000;
  EXPECT_THROW(render_depth_images(V, badF, P), unfold::Error);
  EXPECT_THROW(normalize_pose(V, badF), unfold::Error);
  EXPECT_THROW(normalize_pose(Eigen::MatrixXd::Zero(4, 3), Eigen::MatrixXi::Zero(0, 3)), unfold::Error);
  Eigen::MatrixXd Vn = V;
  Vn(0, 0) = std::nan("");
  EXPECT_THROW(normalize_pose(Vn, F), unfold::Error);
}

/// Largest side, in pixels, of the bounding box of the covered pixels.
int covered_extent(const DepthImage& im) {
  int x0 = im.size, x1 = -1, y0 = im.size, y1 = -1;
  for (int y = 0; y < im.size; ++y)
    for (int x = 0; x < im.size; ++x)
      if (im.at(x, y) > 0) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  return x1 < 0 ? 0 : std::max(x1 - x0, y1 - y0) + 1;
}

TEST(DepthImages, FitEachViewFramesTheSurfaceInEveryView) {
  // A needle (semi-axes 1, 0.1, 0.1) seen end-on covers a disk of radius 0.1 in the unit
  // sphere's picture; framed on its own bounding square every view spans 1 - margin of the
  // picture, end-on views included.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  ellipsoid(3, 1.0, 0.1, 0.1, V, F);
  const int size = 128;
  const Eigen::Matrix<double, 66, 3> P = cmbof_viewpoints();
  std::vector<DepthCamera> cameras;
  for (int v = 0; v < 66; ++v) cameras.push_back(depth_camera(P.row(v).transpose()));
  ViewFraming fit;
  fit.fit_each_view = true;
  fit.margin = 0.1;
  const auto unit = render_depth_images(V, F, cameras, size);
  const auto framed = render_depth_images(V, F, cameras, size, fit);
  int end_on = -1;
  for (int v = 0; v < 66; ++v)
    if (std::abs(P(v, 0)) > 0.99 * P.row(v).norm()) end_on = v;
  ASSERT_GE(end_on, 0);
  EXPECT_NEAR(covered_extent(unit[end_on]), 0.1 * size, 3.0);
  for (int v = 0; v < 66; ++v) EXPECT_NEAR(covered_extent(framed[v]), 0.9 * size, 2.0) << "view " << v;
  fit.margin = 1.0;
  EXPECT_THROW(render_depth_images(V, F, cameras, size, fit), unfold::Error);
}

TEST(DepthImages, VerticesNoFaceUsesAreIgnored) {
  // A stray vertex far outside the unit ball (real files carry unreferenced ones) must neither be
  // refused nor frame the views: the images equal those of the surface alone.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  ellipsoid(2, 1.0, 0.3, 0.2, V, F);
  Eigen::MatrixXd V_stray(V.rows() + 1, 3);
  V_stray << V, Eigen::RowVector3d(5.0, -7.0, 3.0);
  const std::vector<DepthCamera> cameras = cmbof_cameras();
  for (const bool fit_each_view : {false, true}) {
    ViewFraming framing;
    framing.fit_each_view = fit_each_view;
    const auto alone = render_depth_images(V, F, cameras, 64, framing);
    const auto stray = render_depth_images(V_stray, F, cameras, 64, framing);
    ASSERT_EQ(alone.size(), stray.size());
    for (std::size_t k = 0; k < alone.size(); ++k) EXPECT_EQ(alone[k].depth, stray[k].depth) << "view " << k;
  }
  // A vertex of the surface that far is still refused.
  Eigen::MatrixXd V_far = V;
  V_far.row(F(0, 0)) << 5.0, -7.0, 3.0;
  EXPECT_THROW(render_depth_images(V_far, F, cameras, 64), unfold::Error);
}

TEST(DepthImages, FastOnA25kTriangleMesh) {
  Eigen::MatrixXi F;
  const Eigen::MatrixXd N = normalized_example(12500, F);
  double seconds = 1e9;  // best of 3: another test running beside this one (ctest -j2) takes cores
  for (int run = 0; run < 3; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto images = render_depth_images(N, F, cmbof_viewpoints(), 256);
    seconds = std::min(seconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_EQ(images.size(), 66u);
  }
  std::printf("render_depth_images: %lld triangles, 66 x 256^2 in %.3f s (best of 3)\n", static_cast<long long>(F.rows()), seconds);
  EXPECT_LT(seconds, 2.0);  // typically well under 0.2 s; loose for busy machines
}

TEST(DepthImages, OctahedralRotationTurnsImagesByQuarterTurns) {
  // The shape turned by R_k, seen by camera perm[k][v], is the shape seen by camera v turned in
  // the picture by a multiple of 90 degrees: pixel for pixel, up to rasterizer rounding. Also
  // when every view is framed on its bounding square (which turns with the picture).
  Eigen::MatrixXi F;
  const Eigen::MatrixXd N = normalized_example(1000, F);
  const auto cameras = cmbof_cameras();
  const auto R = cmbof_rotations();
  const auto perms = cmbof_view_permutations();
  const int size = 64;
  for (const ViewFraming framing : {ViewFraming{}, ViewFraming{0.05, true}}) {
    SCOPED_TRACE(framing.fit_each_view ? "framed per view" : "unit square");
    const auto base = render_depth_images(N, F, cameras, size, framing);
    for (int k : {1, 5, 13, 23}) {
      const auto turned = render_depth_images((N * R[k].transpose()).eval(), F, cameras, size, framing);
      for (int v = 0; v < 66; ++v) {
        const DepthImage& a = base[v];
        const DepthImage& b = turned[perms[k][v]];
        int best = 0;
        for (int quarter = 0; quarter < 4; ++quarter) {
          int equal = 0;
          for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
              int tx = x, ty = y;
              for (int q = 0; q < quarter; ++q) std::tie(tx, ty) = std::make_pair(size - 1 - ty, tx);
              equal += std::abs(a.at(x, y) - b.at(tx, ty)) < 1e-5f;
            }
          best = std::max(best, equal);
        }
        EXPECT_GE(best, size * size - 8) << "rotation " << k << " view " << v;
      }
    }
  }
}
