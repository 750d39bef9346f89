#include "unfold/descriptor/depth_images.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "unfold/align/pca_alignment.hpp"
#include "unfold/align/rectilinearity.hpp"
#include "unfold/common/error.hpp"
#include "unfold/descriptor/view_sphere.hpp"
#include "unfold/render/render.hpp"

namespace unfold::descriptor {
namespace {

constexpr int kSubpixelBits = 8;  // fixed-point screen coordinates: 1/256 pixel
constexpr std::int64_t kSubpixel = std::int64_t{1} << kSubpixelBits;
constexpr float kMinDepth = 1.0f / 65536.0f;

/// One view rendered into `out` (size x size, pre-filled with 0). fit: the picture is the
/// surface's bounding square in this view (centred, its half-side mapped to 1 - margin) instead of
/// the square [-1, 1]^2; the square spans the vertices of F only.
void rasterize_view(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const DepthCamera& cam, int size, bool fit,
                    double margin, std::vector<std::int64_t>& X, std::vector<std::int64_t>& Y, std::vector<float>& Z,
                    std::vector<float>& out) {
  const Eigen::Index n = V.rows();
  X.resize(n);
  Y.resize(n);
  Z.resize(n);
  const double half = 0.5 * size * static_cast<double>(kSubpixel);
  auto picture = [&](Eigen::Index i) {  // (right, up) coordinates of vertex i
    return Eigen::Vector2d(V(i, 0) * cam.right.x() + V(i, 1) * cam.right.y() + V(i, 2) * cam.right.z(),
                           V(i, 0) * cam.up.x() + V(i, 1) * cam.up.y() + V(i, 2) * cam.up.z());
  };
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double scale = 1.0 - margin;
  if (fit && F.rows() > 0) {
    Eigen::Vector2d lo = picture(F(0, 0)), hi = lo;
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2d p = picture(F(f, k));
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    centre = 0.5 * (lo + hi);
    const double half_side = 0.5 * (hi - lo).maxCoeff();
    if (half_side > 0.0) scale /= half_side;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d p = (picture(i) - centre) * scale;
    const double px = p.x(), py = p.y();
    const double pz = V(i, 0) * cam.towards.x() + V(i, 1) * cam.towards.y() + V(i, 2) * cam.towards.z();
    X[i] = std::llround((px + 1.0) * half);
    Y[i] = std::llround((1.0 - py) * half);
    Z[i] = static_cast<float>(0.5 * (1.0 + pz));
  }
  const std::int64_t last = size - 1;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    // Twice the signed area in subpixel^2 units; make it positive (two-sided drawing).
    std::int64_t area = (X[b] - X[a]) * (Y[c] - Y[a]) - (Y[b] - Y[a]) * (X[c] - X[a]);
    if (area == 0) continue;  // degenerate on screen: its neighbours cover the pixels
    if (area < 0) {
      std::swap(b, c);
      area = -area;
    }
    const std::int64_t ax = X[a], ay = Y[a], bx = X[b], by = Y[b], cx = X[c], cy = Y[c];
    // Pixel centres are at (i + 1/2) pixels = i * kSubpixel + kSubpixel / 2.
    auto first_pixel = [](std::int64_t lo) {  // smallest i with centre >= lo
      const std::int64_t t = lo - kSubpixel / 2;
      return t <= 0 ? -((-t) >> kSubpixelBits) : ((t + kSubpixel - 1) >> kSubpixelBits);
    };
    auto last_pixel = [](std::int64_t hi) {  // largest i with centre <= hi
      const std::int64_t t = hi - kSubpixel / 2;
      return t >= 0 ? (t >> kSubpixelBits) : -((-t + kSubpixel - 1) >> kSubpixelBits);
    };
    const std::int64_t x0 = std::max<std::int64_t>(0, first_pixel(std::min({ax, bx, cx})));
    const std::int64_t x1 = std::min<std::int64_t>(last, last_pixel(std::max({ax, bx, cx})));
    const std::int64_t y0 = std::max<std::int64_t>(0, first_pixel(std::min({ay, by, cy})));
    const std::int64_t y1 = std::min<std::int64_t>(last, last_pixel(std::max({ay, by, cy})));
    if (x0 > x1 || y0 > y1) continue;
    // Edge functions E_pq(P) = (q - p) x (P - p); all >= 0 inside (inclusive: shared edges are
    // covered by both triangles, so there are no cracks). w_a = E_bc, w_b = E_ca, w_c = E_ab.
    const std::int64_t sx = x0 * kSubpixel + kSubpixel / 2, sy = y0 * kSubpixel + kSubpixel / 2;
    auto edge = [&](std::int64_t px, std::int64_t py, std::int64_t qx, std::int64_t qy) {
      return (qx - px) * (sy - py) - (qy - py) * (sx - px);
    };
    std::int64_t ea_row = edge(bx, by, cx, cy), eb_row = edge(cx, cy, ax, ay), ec_row = edge(ax, ay, bx, by);
    const std::int64_t ea_dx = -(cy - by) * kSubpixel, ea_dy = (cx - bx) * kSubpixel;
    const std::int64_t eb_dx = -(ay - cy) * kSubpixel, eb_dy = (ax - cx) * kSubpixel;
    const std::int64_t ec_dx = -(by - ay) * kSubpixel, ec_dy = (bx - ax) * kSubpixel;
    const double inv_area = 1.0 / static_cast<double>(area);
    const double za = Z[a], dzb = (Z[b] - Z[a]) * inv_area, dzc = (Z[c] - Z[a]) * inv_area;
    for (std::int64_t y = y0; y <= y1; ++y) {
      std::int64_t ea = ea_row, eb = eb_row, ec = ec_row;
      float* row = out.data() + y * size;
      for (std::int64_t x = x0; x <= x1; ++x) {
        if ((ea | eb | ec) >= 0) {
          const float z = static_cast<float>(za + static_cast<double>(eb) * dzb + static_cast<double>(ec) * dzc);
          const float d = std::clamp(z, kMinDepth, 1.0f);
          if (d > row[x]) row[x] = d;
        }
        ea += ea_dx;
        eb += eb_dx;
        ec += ec_dx;
      }
      ea_row += ea_dy;
      eb_row += eb_dy;
      ec_row += ec_dy;
    }
  }
}

}  // namespace

namespace {

// (V - centre) R^T scaled so that the vertex of F farthest from the origin is at distance 1.
Eigen::MatrixXd centred_rotated_unit(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::RowVector3d& centre,
                                     const Eigen::Matrix3d& R) {
  Eigen::MatrixXd W = (V.rowwise() - centre) * R.transpose();
  double radius = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) radius = std::max(radius, W.row(F(f, k)).squaredNorm());
  radius = std::sqrt(radius);
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw Error("normalize_pose", "the surface has no extent around its centroid");
  W /= radius;
  return W;
}

// Covered pixels of the three axis views at 256 x 256 on the unit square.
long covered_pixels_along_axes(const Eigen::MatrixXd& W, const Eigen::MatrixXi& F) {
  const std::vector<DepthCamera> cameras = {depth_camera(Eigen::Vector3d::UnitX()), depth_camera(Eigen::Vector3d::UnitY()),
                                            depth_camera(Eigen::Vector3d::UnitZ())};
  long covered = 0;
  for (const DepthImage& image : render_depth_images(W, F, cameras, 256))
    covered += std::count_if(image.depth.begin(), image.depth.end(), [](float d) { return d > 0.0f; });
  return covered;
}

}  // namespace

Eigen::MatrixXd normalize_pose(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  return normalize_pose(V, F, PoseNormalization::pca);
}

Eigen::MatrixXd normalize_pose(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, PoseNormalization mode) {
  render::validate_mesh(V, F, "normalize_pose");
  const align::PrincipalFrame frame = align::principal_frame(V, F);
  Eigen::MatrixXd W = centred_rotated_unit(V, F, frame.centre, frame.axes.transpose());
  if (mode == PoseNormalization::pca) return W;
  const Eigen::MatrixXd C = V.rowwise() - frame.centre;
  const align::RectilinearFrame rect = align::rectilinear_frame(C, F);
  Eigen::MatrixXd W_rect = centred_rotated_unit(V, F, frame.centre, rect.rotation);
  return covered_pixels_along_axes(W_rect, F) < covered_pixels_along_axes(W, F) ? W_rect : W;
}

DepthCamera depth_camera(const Eigen::Vector3d& v, const Eigen::Vector3d& up) {
  const double norm = v.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) throw Error("depth_camera", "the viewpoint must be finite and non-zero");
  DepthCamera cam;
  cam.towards = v / norm;
  Eigen::Vector3d a = up;
  if (a.isZero(0.0)) a = std::abs(cam.towards.z()) > 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  if (!a.allFinite()) throw Error("depth_camera", "the up vector must be finite");
  const Eigen::Vector3d u = a - a.dot(cam.towards) * cam.towards;
  if (!(u.norm() > 1e-9 * a.norm())) throw Error("depth_camera", "the up vector is parallel to the viewpoint");
  cam.up = u.normalized();
  cam.right = (-cam.towards).cross(cam.up);
  return cam;
}

std::vector<DepthCamera> cmbof_cameras() {
  const Eigen::Matrix<double, 66, 3> P = cmbof_viewpoints(), U = cmbof_view_up_vectors();
  std::vector<DepthCamera> cameras;
  for (int v = 0; v < 66; ++v) cameras.push_back(depth_camera(P.row(v).transpose(), U.row(v).transpose()));
  return cameras;
}

std::vector<DepthImage> render_depth_images(const Eigen::MatrixXd& V_normalized, const Eigen::MatrixXi& F,
                                            const std::vector<DepthCamera>& cameras, int size,
                                            const ViewFraming& framing) {
  const std::string context = "render_depth_images";
  render::validate_mesh(V_normalized, F, context);
  if (size < 8 || size > 4096) throw Error(context, "image size must be 8..4096, got " + std::to_string(size));
  if (!(framing.margin >= 0.0 && framing.margin < 1.0)) throw Error(context, "the margin must be in [0, 1)");
  // Vertices no face uses are not drawn: they neither frame the views nor need to be near (the
  // corners of F are checked, as centred_rotated_unit scales by them).
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      if (V_normalized.row(F(f, c)).squaredNorm() > 4.0)
        throw Error(context, "a vertex of the surface is farther than 2 from the origin (normalize the pose first)");
  for (std::size_t k = 0; k < cameras.size(); ++k) {
    const DepthCamera& c = cameras[k];
    Eigen::Matrix3d B;
    B << c.right, c.up, c.towards;
    if (!B.allFinite() || !(B.transpose() * B).isIdentity(1e-9) || !(B.determinant() > 0.0))
      throw Error(context, "camera " + std::to_string(k) + " is not a right-handed orthonormal frame");
  }
  std::vector<DepthImage> images(cameras.size());
  tbb::parallel_for(std::size_t{0}, cameras.size(), [&](std::size_t k) {
    thread_local std::vector<std::int64_t> X, Y;
    thread_local std::vector<float> Z;
    DepthImage& image = images[k];
    image.size = size;
    image.depth.assign(static_cast<std::size_t>(size) * size, 0.0f);
    rasterize_view(V_normalized, F, cameras[k], size, framing.fit_each_view, framing.margin, X, Y, Z, image.depth);
  });
  return images;
}

std::vector<DepthImage> render_depth_images(const Eigen::MatrixXd& V_normalized, const Eigen::MatrixXi& F,
                                            const Eigen::Matrix<double, Eigen::Dynamic, 3>& viewpoints, int size) {
  std::vector<DepthCamera> cameras;
  for (Eigen::Index k = 0; k < viewpoints.rows(); ++k) {
    try {
      cameras.push_back(depth_camera(viewpoints.row(k).transpose()));
    } catch (const Error&) {
      throw Error("render_depth_images", "viewpoint " + std::to_string(k) + " is zero or not finite");
    }
  }
  return render_depth_images(V_normalized, F, cameras, size);
}

}  // namespace unfold::descriptor
