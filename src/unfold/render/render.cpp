// Software rasterizer: per-mesh camera set-up, exact fixed-point triangle setup, then per horizontal
// band of samples (parallel, deterministic): z-buffer, deferred per-sample shading, box downsampling.
#include "unfold/render/render.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "unfold/align/pca_alignment.hpp"
#include "unfold/common/error.hpp"

namespace unfold::render {
namespace {

constexpr int kSubBits = 8;  // fixed-point sub-sample precision of screen coordinates
constexpr std::int64_t kOne = std::int64_t{1} << kSubBits;
constexpr int kBandRows = 24;  // sample rows per band; a multiple of every antialias factor 1..4

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d palette(std::size_t i) {
  static const Eigen::Vector3d colours[] = {
      {0.56, 0.66, 0.86},  // blue-grey
      {0.93, 0.72, 0.38},  // gold
      {0.55, 0.80, 0.60},  // sage
      {0.88, 0.55, 0.55},  // rose
      {0.70, 0.60, 0.85},  // lavender
      {0.60, 0.78, 0.82},  // teal
  };
  return colours[i % (sizeof(colours) / sizeof(colours[0]))];
}

std::uint8_t to_byte(double c) {
  if (!(c > 0.0)) return 0;  // also NaN
  if (c >= 1.0) return 255;
  return static_cast<std::uint8_t>(std::lround(c * 255.0));
}

bool all_finite(const Eigen::Vector3d& v) { return v.allFinite(); }


/// Flips v so that its largest-magnitude coordinate is positive (ties: the first such coordinate).
Eigen::Vector3d positive_sign(const Eigen::Vector3d& v) {
  Eigen::Index k = 0;
  for (Eigen::Index i = 1; i < 3; ++i)
    if (std::abs(v(i)) > std::abs(v(k)) + 1e-9) k = i;
  return v(k) < 0 ? Eigen::Vector3d(-v) : v;
}

/// The coordinate axis (with v's sign) nearest to the unit vector v when it is within about 25
/// degrees of v (files are usually authored axis-aligned: SCAPE stands along +x, the built-in
/// example along +y); v itself otherwise.
Eigen::Vector3d snap_to_axis(const Eigen::Vector3d& v, bool& snapped) {
  Eigen::Index k;
  v.cwiseAbs().maxCoeff(&k);
  snapped = std::abs(v(k)) >= 0.9;
  if (!snapped) return v;
  return v(k) > 0 ? Eigen::Vector3d(Eigen::Vector3d::Unit(k)) : Eigen::Vector3d(-Eigen::Vector3d::Unit(k));
}

/// Unit vector orthogonal to d closest to u; if u is (nearly) parallel to d, the first of the
/// candidates that is not.
Eigen::Vector3d orthogonal_up(const Eigen::Vector3d& d, const Eigen::Vector3d& u,
                              const std::vector<Eigen::Vector3d>& candidates) {
  Eigen::Vector3d w = u - u.dot(d) * d;
  if (w.norm() > 1e-3 * u.norm()) return w.normalized();
  for (const Eigen::Vector3d& c : candidates) {
    w = c - c.dot(d) * d;
    if (w.norm() > 1e-3) return w.normalized();
  }
  // d is a unit vector: some coordinate axis is far from parallel to it.
  Eigen::Index k;
  d.cwiseAbs().minCoeff(&k);
  w = Eigen::Vector3d::Unit(k) - d(k) * d;
  return w.normalized();
}

/// Per-mesh data of the rasterizer.
struct PanelSetup {
  ViewFrame frame;
  Eigen::MatrixXd N;        // unit vertex normals (zero where undefined)
  Eigen::Vector3d base;     // mesh colour
  const Eigen::MatrixXd* C = nullptr;  // per-vertex colours or null
  Eigen::Vector3d to_camera, fill_light, fill_half;  // world-space light directions (unit)
  double scale = 1;         // sample pixels per world unit
  Eigen::Vector2d centre;   // projected centre of the mesh (right, up coordinates)
  Eigen::Vector2d extent;   // projected size (right, up)
  int x0 = 0, x1 = 0;       // panel columns in the output image [x0, x1)
  std::int64_t triangle_offset = 0;
};

/// Screen-space triangle (sample coordinates in fixed point).
struct ScreenTriangle {
  std::int64_t X[3], Y[3];
  float z[3];
  std::int64_t area2 = 0;   // > 0 after setup (vertices 1 and 2 swapped if needed), 0 = skip
  bool swapped = false;     // vertices 1 and 2 swapped for rasterization
  bool back = false;        // the camera sees the face's back side
  int xmin = 0, xmax = -1, ymin = 0, ymax = -1;  // sample bounding box, clipped to the panel
  float h[3];               // heights over the edges opposite each (original) vertex, samples
};

struct Sample {
  float depth;
  std::int32_t triangle;  // global triangle index, -1 = background
  float l1, l2;           // barycentric weights of the original vertices 1 and 2
};

/// x^48, the Blinn-Phong exponent (std::pow is slow per sample).
double pow48(double x) {
  const double x2 = x * x, x4 = x2 * x2, x8 = x4 * x4, x16 = x8 * x8;
  return x16 * x16 * x16;
}

bool top_left(std::int64_t dx, std::int64_t dy) { return dy < 0 || (dy == 0 && dx > 0); }

}  // namespace

void validate_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const std::string& context) {
  if (V.rows() == 0) throw Error(context, "the mesh has no vertices");
  if (V.cols() != 3) throw Error(context, fmt::format("vertices must have 3 coordinates, not {}", V.cols()));
  if (F.rows() == 0) throw Error(context, "the mesh has no faces");
  if (F.cols() != 3) throw Error(context, fmt::format("faces must be triangles (3 columns), not {} columns", F.cols()));
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(V(i, k)))
        throw Error(context, fmt::format("vertex {} has a non-finite coordinate ({}, {}, {})", i, V(i, 0), V(i, 1),
                                         V(i, 2)));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= V.rows())
        throw Error(context, fmt::format("face {} refers to vertex {}, but there are {} vertices", f, F(f, k),
                                         V.rows()));
  const Eigen::RowVector3d p = V.row(F(0, 0));
  double spread = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) spread = std::max(spread, (V.row(F(f, k)) - p).cwiseAbs().maxCoeff());
  if (!(spread > 0)) throw Error(context, "all vertices of the faces coincide; there is nothing to draw");
}

ViewFrame view_frame(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::Vector3d& view_direction,
                     const Eigen::Vector3d& up) {
  validate_mesh(V, F, "render");
  if (!all_finite(view_direction) || !all_finite(up))
    throw Error("render", "the view direction and the up vector must be finite");
  // The area-weighted covariance of the surface (align::principal_frame: exact moments of the
  // uniform area measure, the vertices' when every face is degenerate).
  const align::PrincipalFrame pf = align::principal_frame(V, F);
  const Eigen::Matrix3d cov = pf.axes * pf.variances.asDiagonal() * pf.axes.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // Eigen sorts ascending: column 2 is the largest axis.
  const Eigen::Vector3d e_large = positive_sign(eig.eigenvectors().col(2));
  const Eigen::Vector3d e_mid = positive_sign(eig.eigenvectors().col(1));
  const Eigen::Vector3d e_small = positive_sign(eig.eigenvectors().col(0));

  bool up_snapped = false;
  const Eigen::Vector3d u = up.norm() > 0 ? Eigen::Vector3d(up.normalized()) : snap_to_axis(e_large, up_snapped);
  ViewFrame fr;
  if (view_direction.norm() > 0) {
    fr.direction = view_direction.normalized();
  } else {
    // Principal axes of the surface within the plane orthogonal to up: width and depth.
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - u * u.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig2(P * cov * P);
    // The in-plane eigenvector with the largest eigenvalue is the width axis; the eigenvector
    // along u has eigenvalue ~0, so pick by largest eigenvalue among those orthogonal to u.
    Eigen::Vector3d width = eig2.eigenvectors().col(2);
    if (std::abs(width.dot(u)) > 0.5) width = eig2.eigenvectors().col(1);
    width = positive_sign(width - width.dot(u) * u).normalized();
    if (up_snapped) {
      bool snapped = false;
      width = snap_to_axis(width, snapped);
    }
    const Eigen::Vector3d depth = u.cross(width).normalized();  // right-handed (width, up, depth)
    const double az = 30.0 * kPi / 180.0, el = 15.0 * kPi / 180.0;
    // Camera position direction (from the mesh): in front of the depth axis, turned towards width.
    const Eigen::Vector3d eye = std::cos(el) * (std::cos(az) * depth + std::sin(az) * width) + std::sin(el) * u;
    fr.direction = -eye.normalized();
  }
  fr.up = orthogonal_up(fr.direction, u, {e_large, e_mid, e_small});
  fr.right = fr.direction.cross(fr.up).normalized();
  return fr;
}

Image render_meshes(const std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXi>>& meshes,
                    const RenderOptions& o) {
  if (meshes.empty()) throw Error("render", "no meshes to draw");
  const int n = static_cast<int>(meshes.size());
  if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384)
    throw Error("render", fmt::format("the picture size must be 1..16384 pixels per side, not {} x {}", o.width,
                                      o.height));
  if (o.width < n) throw Error("render", fmt::format("{} panels do not fit in {} pixels", n, o.width));
  if (o.antialias < 1 || o.antialias > 4)
    throw Error("render", fmt::format("antialias must be 1..4, not {}", o.antialias));
  if (!(o.margin >= 0 && o.margin <= 0.45)) throw Error("render", "margin must be in 0..0.45");
  if (!(o.wireframe_width > 0 && o.wireframe_width < 100)) throw Error("render", "wireframe width must be in (0, 100)");
  if (!o.background.allFinite() || !o.wireframe_color.allFinite())
    throw Error("render", "colours must be finite");
  for (const auto& c : o.mesh_colors)
    if (!c.allFinite()) throw Error("render", "mesh colours must be finite");
  if (!o.view_direction.allFinite() || !o.up.allFinite())
    throw Error("render", "the view direction and the up vector must be finite");

  const int ss = o.antialias;
  const int SW = o.width * ss, SH = o.height * ss;

  // ---- per-mesh set-up: camera, normals, projected extent ------------------------------------------
  std::vector<PanelSetup> panels(n);
  std::int64_t total_triangles = 0;
  for (int i = 0; i < n; ++i) {
    const auto& [V, F] = meshes[i];
    const std::string context = fmt::format("render: mesh {}", i + 1);
    validate_mesh(V, F, context);
    PanelSetup& p = panels[i];
    if (i < static_cast<int>(o.vertex_colors.size()) && o.vertex_colors[i].size() > 0) {
      const Eigen::MatrixXd& C = o.vertex_colors[i];
      if (C.rows() != V.rows() || C.cols() != 3)
        throw Error(context, fmt::format("vertex colours must be {} x 3, not {} x {}", V.rows(), C.rows(), C.cols()));
      if (!C.allFinite()) throw Error(context, "vertex colours must be finite");
      p.C = &C;
    }
    p.base = o.mesh_colors.empty() ? palette(i) : o.mesh_colors[i % o.mesh_colors.size()];
    p.frame = view_frame(V, F, o.view_direction, o.up);
    const Eigen::Vector3d& d = p.frame.direction;
    p.to_camera = -d;
    // Fill light from the upper left, somewhat in front.
    p.fill_light = (-d * 0.6 + p.frame.up * 0.7 - p.frame.right * 0.5).normalized();
    p.fill_half = (p.fill_light + p.to_camera).normalized();

    // Vertex normals: area-weighted face normals.
    p.N = Eigen::MatrixXd::Zero(V.rows(), 3);
    Eigen::Vector2d lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      const Eigen::RowVector3d nf = (b - a).cross(c - a).transpose();
      for (int k = 0; k < 3; ++k) {
        p.N.row(F(f, k)) += nf;
        const Eigen::Vector3d q = V.row(F(f, k));
        const Eigen::Vector2d s(q.dot(p.frame.right), q.dot(p.frame.up));
        lo = lo.cwiseMin(s);
        hi = hi.cwiseMax(s);
      }
    }
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      const double len = p.N.row(v).norm();
      if (len > 0) p.N.row(v) /= len;
    }
    p.centre = 0.5 * (lo + hi);
    p.extent = hi - lo;
    p.x0 = static_cast<int>(static_cast<std::int64_t>(o.width) * i / n);
    p.x1 = static_cast<int>(static_cast<std::int64_t>(o.width) * (i + 1) / n);
    p.triangle_offset = total_triangles;
    total_triangles += F.rows();
  }
  if (total_triangles > std::numeric_limits<std::int32_t>::max())
    throw Error("render", "too many triangles");

  // Scales (sample pixels per world unit) fitting each mesh in its panel.
  for (auto& p : panels) {
    const double avail_w = (p.x1 - p.x0) * ss * (1.0 - 2.0 * o.margin);
    const double avail_h = SH * (1.0 - 2.0 * o.margin);
    double s = std::numeric_limits<double>::infinity();
    const double ext_max = p.extent.maxCoeff();
    if (p.extent.x() > 1e-12 * ext_max) s = std::min(s, avail_w / p.extent.x());
    if (p.extent.y() > 1e-12 * ext_max) s = std::min(s, avail_h / p.extent.y());
    if (!std::isfinite(s)) {
      // Seen exactly edge-on (a flat mesh viewed along its plane): nothing to fill, any scale.
      s = std::min(avail_w, avail_h) / std::max(ext_max, 1e-300);
      if (!std::isfinite(s)) s = 1.0;
    }
    p.scale = s;
  }
  if (o.same_scale) {
    double s = std::numeric_limits<double>::infinity();
    for (const auto& p : panels) s = std::min(s, p.scale);
    for (auto& p : panels) p.scale = s;
  }

  // ---- triangle set-up (parallel, each triangle writes its own slot) ----------------------------------
  std::vector<ScreenTriangle> tris(static_cast<std::size_t>(total_triangles));
  std::vector<std::int32_t> tri_mesh(tris.size());
  for (int i = 0; i < n; ++i) {
    const auto& [V, F] = meshes[i];
    const PanelSetup& p = panels[i];
    const double cx = (p.x0 + p.x1) * 0.5 * ss, cy = SH * 0.5;
    const double limit = 4.0 * (SW + SH);  // clamp far-away coordinates (int64 safety)
    const int px0 = p.x0 * ss, px1 = p.x1 * ss - 1;
    const Eigen::Vector3d centroid_depth_ref = V.row(F(0, 0)).transpose();
    const double z_ref = centroid_depth_ref.dot(p.frame.direction);
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, F.rows(), 4096), [&](const auto& r) {
      for (Eigen::Index f = r.begin(); f != r.end(); ++f) {
        const std::size_t t = static_cast<std::size_t>(p.triangle_offset + f);
        tri_mesh[t] = i;
        ScreenTriangle& s = tris[t];
        double sx[3], sy[3];
        Eigen::Vector3d w[3];
        for (int k = 0; k < 3; ++k) {
          w[k] = V.row(F(f, k)).transpose();
          sx[k] = std::clamp(cx + p.scale * (w[k].dot(p.frame.right) - p.centre.x()), -limit, limit);
          sy[k] = std::clamp(cy - p.scale * (w[k].dot(p.frame.up) - p.centre.y()), -limit, limit);
          s.X[k] = std::llround(sx[k] * kOne);
          s.Y[k] = std::llround(sy[k] * kOne);
          s.z[k] = static_cast<float>(w[k].dot(p.frame.direction) - z_ref);
        }
        const Eigen::Vector3d fn = (w[1] - w[0]).cross(w[2] - w[0]);
        s.back = fn.dot(p.frame.direction) > 0;
        // Edge heights in sample pixels (for the wireframe), from the double coordinates.
        const double a2 = std::abs((sx[1] - sx[0]) * (sy[2] - sy[0]) - (sy[1] - sy[0]) * (sx[2] - sx[0]));
        for (int k = 0; k < 3; ++k) {
          const int a = (k + 1) % 3, b = (k + 2) % 3;
          const double len = std::hypot(sx[b] - sx[a], sy[b] - sy[a]);
          s.h[k] = len > 0 ? static_cast<float>(a2 / len) : 0.0f;
        }
        std::int64_t area2 = (s.X[1] - s.X[0]) * (s.Y[2] - s.Y[0]) - (s.Y[1] - s.Y[0]) * (s.X[2] - s.X[0]);
        if (area2 < 0) {
          std::swap(s.X[1], s.X[2]);
          std::swap(s.Y[1], s.Y[2]);
          std::swap(s.z[1], s.z[2]);
          s.swapped = true;
          area2 = -area2;
        }
        s.area2 = area2;
        if (area2 == 0) continue;
        const std::int64_t xlo = std::min({s.X[0], s.X[1], s.X[2]}), xhi = std::max({s.X[0], s.X[1], s.X[2]});
        const std::int64_t ylo = std::min({s.Y[0], s.Y[1], s.Y[2]}), yhi = std::max({s.Y[0], s.Y[1], s.Y[2]});
        // Samples whose centre (x + 1/2) lies in [lo, hi].
        auto first = [](std::int64_t lo) { return static_cast<int>((lo - kOne / 2 + kOne - 1) >> kSubBits); };
        auto last = [](std::int64_t hi) { return static_cast<int>((hi - kOne / 2) >> kSubBits); };
        s.xmin = std::max(first(xlo), px0);
        s.xmax = std::min(last(xhi), px1);
        s.ymin = std::max(first(ylo), 0);
        s.ymax = std::min(last(yhi), SH - 1);
      }
    });
  }

  // ---- binning into bands of sample rows (serial, in triangle order: deterministic) --------------------
  const int bands = (SH + kBandRows - 1) / kBandRows;
  std::vector<std::int64_t> band_start(bands + 1, 0);
  for (const auto& s : tris)
    if (s.area2 > 0 && s.xmin <= s.xmax && s.ymin <= s.ymax)
      for (int b = s.ymin / kBandRows; b <= s.ymax / kBandRows; ++b) ++band_start[b + 1];
  for (int b = 0; b < bands; ++b) band_start[b + 1] += band_start[b];
  std::vector<std::int32_t> band_tris(static_cast<std::size_t>(band_start[bands]));
  {
    std::vector<std::int64_t> fill(band_start.begin(), band_start.end() - 1);
    for (std::size_t t = 0; t < tris.size(); ++t) {
      const auto& s = tris[t];
      if (s.area2 > 0 && s.xmin <= s.xmax && s.ymin <= s.ymax)
        for (int b = s.ymin / kBandRows; b <= s.ymax / kBandRows; ++b)
          band_tris[static_cast<std::size_t>(fill[b]++)] = static_cast<std::int32_t>(t);
    }
  }

  // ---- shading --------------------------------------------------------------------------------------
  Image img;
  img.width = o.width;
  img.height = o.height;
  img.rgb.assign(static_cast<std::size_t>(o.width) * o.height * 3, 0);
  const std::uint8_t bg[3] = {to_byte(o.background.x()), to_byte(o.background.y()), to_byte(o.background.z())};
  const double half_wire = 0.5 * o.wireframe_width * ss;
  constexpr double kAmbient = 0.16, kHead = 0.66, kFill = 0.26, kSpecular = 0.16;

  auto shade = [&](const Sample& smp, std::uint8_t out[3]) {
    if (smp.triangle < 0) {
      out[0] = bg[0], out[1] = bg[1], out[2] = bg[2];
      return;
    }
    const int m = tri_mesh[static_cast<std::size_t>(smp.triangle)];
    const PanelSetup& p = panels[m];
    const auto& [V, F] = meshes[m];
    const Eigen::Index f = smp.triangle - p.triangle_offset;
    const int v0 = F(f, 0), v1 = F(f, 1), v2 = F(f, 2);
    const double l1 = smp.l1, l2 = smp.l2, l0 = 1.0 - l1 - l2;
    Eigen::Vector3d nrm = l0 * p.N.row(v0).transpose() + l1 * p.N.row(v1).transpose() + l2 * p.N.row(v2).transpose();
    const ScreenTriangle& s = tris[static_cast<std::size_t>(smp.triangle)];
    const double len = nrm.norm();
    if (len > 1e-8) {
      nrm /= len;
    } else {
      const Eigen::Vector3d a = V.row(v0), b = V.row(v1), c = V.row(v2);
      nrm = (b - a).cross(c - a).normalized();
    }
    if (s.back) nrm = -nrm;  // two-sided lighting
    Eigen::Vector3d base = p.base;
    if (p.C) base = l0 * p.C->row(v0).transpose() + l1 * p.C->row(v1).transpose() + l2 * p.C->row(v2).transpose();
    const double head = std::max(0.0, nrm.dot(p.to_camera));
    const double fill = std::max(0.0, nrm.dot(p.fill_light));
    const double spec = kSpecular * pow48(head) + 0.5 * kSpecular * pow48(std::max(0.0, nrm.dot(p.fill_half)));
    Eigen::Vector3d c = base * (kAmbient + kHead * head + kFill * fill) + Eigen::Vector3d::Constant(spec);
    if (o.wireframe) {
      const double d = std::min({l0 * s.h[0], l1 * s.h[1], l2 * s.h[2]});
      if (d < half_wire) c = 0.15 * c + 0.85 * o.wireframe_color;
    }
    out[0] = to_byte(c.x()), out[1] = to_byte(c.y()), out[2] = to_byte(c.z());
  };

  // ---- per band: rasterize its triangles in index order into a band buffer, then shade and
  // downsample its output rows. Bands are independent, so the result does not depend on threads.
  const int count = ss * ss;
  // Pixels showing each mesh, per band (each band writes its own row, so no thread shares one).
  std::vector<std::int64_t> band_covered(static_cast<std::size_t>(bands) * n, 0);
  tbb::enumerable_thread_specific<std::vector<Sample>> band_buffers;
  tbb::parallel_for(tbb::blocked_range<int>(0, bands, 1), [&](const tbb::blocked_range<int>& r) {
    std::vector<Sample>& samples = band_buffers.local();
    for (int b = r.begin(); b != r.end(); ++b) {
      const int row0 = b * kBandRows, row1 = std::min(SH, row0 + kBandRows) - 1;
      samples.assign(static_cast<std::size_t>(SW) * (row1 - row0 + 1),
                     Sample{std::numeric_limits<float>::infinity(), -1, 0.f, 0.f});
      for (std::int64_t j = band_start[b]; j < band_start[b + 1]; ++j) {
        const std::int32_t t = band_tris[static_cast<std::size_t>(j)];
        const ScreenTriangle& s = tris[static_cast<std::size_t>(t)];
        const int y0 = std::max(s.ymin, row0), y1 = std::min(s.ymax, row1);
        // Edge k runs from vertex (k+1)%3 to (k+2)%3 and is opposite vertex k.
        std::int64_t ax[3], ay[3], dx[3], dy[3], bias[3];
        for (int k = 0; k < 3; ++k) {
          const int a = (k + 1) % 3, c = (k + 2) % 3;
          ax[k] = s.X[a];
          ay[k] = s.Y[a];
          dx[k] = s.X[c] - s.X[a];
          dy[k] = s.Y[c] - s.Y[a];
          bias[k] = top_left(dx[k], dy[k]) ? 0 : -1;
        }
        const double inv_area = 1.0 / static_cast<double>(s.area2);
        const float dz1 = s.z[1] - s.z[0], dz2 = s.z[2] - s.z[0];
        for (int y = y0; y <= y1; ++y) {
          const std::int64_t Py = static_cast<std::int64_t>(y) * kOne + kOne / 2;
          const std::int64_t Px = static_cast<std::int64_t>(s.xmin) * kOne + kOne / 2;
          std::int64_t e[3], step[3];
          for (int k = 0; k < 3; ++k) {
            e[k] = dx[k] * (Py - ay[k]) - dy[k] * (Px - ax[k]);
            step[k] = -dy[k] * kOne;
          }
          Sample* row = &samples[static_cast<std::size_t>(y - row0) * SW];
          for (int x = s.xmin; x <= s.xmax; ++x) {
            if (e[0] + bias[0] >= 0 && e[1] + bias[1] >= 0 && e[2] + bias[2] >= 0) {
              const float l1 = static_cast<float>(e[1] * inv_area), l2 = static_cast<float>(e[2] * inv_area);
              const float z = s.z[0] + l1 * dz1 + l2 * dz2;
              Sample& smp = row[x];
              if (z < smp.depth) {
                smp.depth = z;
                smp.triangle = t;
                if (s.swapped) {
                  smp.l1 = l2;
                  smp.l2 = l1;
                } else {
                  smp.l1 = l1;
                  smp.l2 = l2;
                }
              }
            }
            e[0] += step[0];
            e[1] += step[1];
            e[2] += step[2];
          }
        }
      }
      // Shade and average the k x k samples of each output pixel of this band.
      for (int y = row0 / ss; y <= row1 / ss; ++y)
        for (int x = 0; x < o.width; ++x) {
          int sum[3] = {0, 0, 0};
          int shown = -1;  // the mesh of the pixel's first covered sample
          for (int j = 0; j < ss; ++j)
            for (int i = 0; i < ss; ++i) {
              std::uint8_t c[3];
              const Sample& smp = samples[static_cast<std::size_t>(y * ss + j - row0) * SW + (x * ss + i)];
              if (shown < 0 && smp.triangle >= 0) shown = tri_mesh[static_cast<std::size_t>(smp.triangle)];
              shade(smp, c);
              sum[0] += c[0], sum[1] += c[1], sum[2] += c[2];
            }
          if (shown >= 0) ++band_covered[static_cast<std::size_t>(b) * n + shown];
          std::uint8_t* px = &img.rgb[3 * (static_cast<std::size_t>(y) * o.width + x)];
          for (int k = 0; k < 3; ++k) px[k] = static_cast<std::uint8_t>((sum[k] + count / 2) / count);
        }
    }
  });

  img.covered_pixels.assign(n, 0);
  for (int b = 0; b < bands; ++b)
    for (int i = 0; i < n; ++i) img.covered_pixels[i] += band_covered[static_cast<std::size_t>(b) * n + i];

  // ---- panel separators ---------------------------------------------------------------------------------
  if (o.panel_separator && n > 1) {
    const int ya = static_cast<int>(std::lround(0.04 * o.height));
    const int yb = o.height - ya;
    std::uint8_t line[3];
    for (int k = 0; k < 3; ++k) line[k] = to_byte(0.82 * o.background(k) + (o.background(k) < 0.2 ? 0.2 : 0.0));
    for (int i = 1; i < n; ++i) {
      const int x = panels[i].x0;
      for (int y = ya; y < yb; ++y) {
        std::uint8_t* px = &img.rgb[3 * (static_cast<std::size_t>(y) * o.width + x)];
        px[0] = line[0], px[1] = line[1], px[2] = line[2];
      }
    }
  }
  return img;
}

Image render_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const RenderOptions& options) {
  return render_meshes({{V, F}}, options);
}

}  // namespace unfold::render
