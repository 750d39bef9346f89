// The built-in articulated example: a humanoid (ellipsoidal torso, neck, head, two arms, two
// legs) in a star-shaped rest pose, with a few dozen small smooth bumps as surface details.
//
// Construction
//  1. Rest shape (limbs straight) = smooth union (polynomial smooth-min) of signed distance
//     functions: ellipsoids for torso and head, a capsule for the neck, tapered capsules
//     ("round cones") for the limbs. It is polygonized and remeshed once per resolution
//     (implicit_surface_mesher.cpp) and cached, so every pose of one resolution shares F and the
//     vertex order.
//  2. Bumps: displacements along the rest normal with a compact C2 kernel, height
//     bump_height x local limb radius. They are applied to the rest mesh before posing, so they
//     ride along with the skin. The connectivity does not depend on bump_height.
//  3. Posing: every limb has a root joint (shoulder / hip) and a middle joint (elbow / knee). A
//     joint rotates the part of the limb beyond it about an axis through the joint centre,
//     perpendicular to the limb; inside a blend zone of half-width 2-2.5 limb radii around the
//     joint the rotation angle ramps smoothly (smoothstep of the axial coordinate). This "partial
//     rotation" skinning keeps the Jacobian positive (the angle gradient times the limb radius
//     stays below 1), so a bent joint deforms smoothly without folding. At bend 1 root joints
//     bend up to 70 degrees and middle joints up to 90 degrees, about random axes perpendicular
//     to the limb. Angles and axes are drawn from pose_seed with std::mt19937 (uniform doubles
//     built from its raw outputs, so the draws are the same with every standard library); a pose is rejected and redrawn when a
//     capsule test of the posed skeleton finds a limb near another limb or the body at bend
//     0.25, 0.5, 0.75 or 1, so pose(seed, bend) is one continuous family in bend.
//  Units: the rest pose is scaled to a height of about 1 (head top to feet), torso centre at the
//  origin, y up, x to the figure's left, z to its front.
#include "unfold/example/articulated_shape.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <vector>

#include "unfold/example/articulated_shape_detail.hpp"
#include "unfold/example/implicit_surface_mesher.hpp"

namespace unfold::example {

namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Signed distance primitives.

double sd_ellipsoid(const Vec3& p, const Vec3& c, const Vec3& r) {
  const Vec3 q = p - c;
  const double k0 = q.cwiseQuotient(r).norm();
  const double k1 = q.cwiseQuotient(r.cwiseProduct(r)).norm();
  if (k1 < 1e-12) return -r.minCoeff();
  return k0 * (k0 - 1.0) / k1;
}

double sd_capsule(const Vec3& p, const Vec3& a, const Vec3& b, double r) {
  const Vec3 pa = p - a, ba = b - a;
  const double h = std::clamp(pa.dot(ba) / ba.squaredNorm(), 0.0, 1.0);
  return (pa - h * ba).norm() - r;
}

// Exact distance to a round cone (the convex hull of two spheres), after Inigo Quilez.
double sd_round_cone(const Vec3& p, const Vec3& a, const Vec3& b, double r1, double r2) {
  const Vec3 ba = b - a;
  const double l2 = ba.squaredNorm();
  const double rr = r1 - r2;
  const double a2 = l2 - rr * rr;
  const double il2 = 1.0 / l2;
  const Vec3 pa = p - a;
  const double y = pa.dot(ba);
  const double z = y - l2;
  const double x2 = (pa * l2 - ba * y).squaredNorm();
  const double y2 = y * y * l2;
  const double z2 = z * z * l2;
  const double k = (rr > 0 ? 1.0 : (rr < 0 ? -1.0 : 0.0)) * rr * rr * x2;
  if ((z > 0 ? 1.0 : (z < 0 ? -1.0 : 0.0)) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - r2;
  if ((y > 0 ? 1.0 : (y < 0 ? -1.0 : 0.0)) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - r1;
  return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - r1;
}

// Polynomial smooth minimum (C1), blend width k.
double smin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

double smoothstep01(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Deterministic uniform double in [0, 1) from raw mt19937 outputs (53 random bits).
double uniform01(std::mt19937& gen) {
  const std::uint32_t a = gen() >> 5, b = gen() >> 6;
  return (static_cast<double>(a) * 67108864.0 + static_cast<double>(b)) / 9007199254740992.0;
}

// ---------------------------------------------------------------------------------------------
// The model, in design units (height about 1.2; scaled by kScale on output).

struct Limb {
  Vec3 start = Vec3::Zero();  // axis start, inside the torso
  Vec3 dir = Vec3::UnitX();   // unit axis direction (rest pose)
  double length = 1, r0 = 0.1, r1 = 0.1;  // round cone: radius r0 at start, r1 at the tip
  double s_root = 0, s_mid = 0;           // joint positions along the axis
  double a_root = 0, a_mid = 0;           // blend half-widths
  double max_root_deg = 0, max_mid_deg = 0;
  Vec3 e1 = Vec3::UnitY(), e2 = Vec3::UnitZ();  // unit vectors perpendicular to dir

  double radius(double s) const { return r0 + (r1 - r0) * std::clamp(s / length, 0.0, 1.0); }
  Vec3 at(double s) const { return start + s * dir; }
  Vec3 tip() const { return at(length); }
};

struct Bump {
  Vec3 center;        // on the rest surface
  double radius;      // support radius of the kernel
  double local_size;  // local limb radius (height = bump_height * local_size * amplitude)
  double amplitude;
};

struct Model {
  Vec3 torso_c{0.0, 0.0, 0.0}, torso_r{0.12, 0.19, 0.075};
  Vec3 neck_a{0.0, 0.14, 0.0}, neck_b{0.0, 0.23, 0.0};
  double neck_r = 0.04;
  Vec3 head_c{0.0, 0.29, 0.005}, head_r{0.065, 0.08, 0.07};
  double k_body = 0.03, k_limb = 0.035;
  std::array<Limb, 4> limbs;
  std::vector<Bump> bumps;
  Vec3 box_lo, box_hi;

  Model() {
    const double arm_angle = 20.0 * kPi / 180.0, leg_angle = 14.0 * kPi / 180.0;
    for (int side = 0; side < 2; ++side) {
      const double sx = side == 0 ? 1.0 : -1.0;
      Limb arm;
      arm.start = Vec3(0.05 * sx, 0.12, 0.0);
      arm.dir = Vec3(sx * std::cos(arm_angle), -std::sin(arm_angle), 0.0);
      arm.length = 0.56;
      arm.r0 = 0.04;
      arm.r1 = 0.027;
      arm.s_root = 0.20;
      arm.s_mid = 0.39;
      arm.max_root_deg = 70.0;
      arm.max_mid_deg = 90.0;
      limbs[static_cast<std::size_t>(side)] = arm;
      Limb leg;
      leg.start = Vec3(0.07 * sx, -0.11, 0.0);
      leg.dir = Vec3(sx * std::sin(leg_angle), -std::cos(leg_angle), 0.0);
      leg.length = 0.70;
      leg.r0 = 0.056;
      leg.r1 = 0.038;
      leg.s_root = 0.25;
      leg.s_mid = 0.49;
      leg.max_root_deg = 70.0;
      leg.max_mid_deg = 90.0;
      limbs[static_cast<std::size_t>(2 + side)] = leg;
    }
    for (Limb& l : limbs) {
      l.a_root = 2.0 * l.radius(l.s_root);
      l.a_mid = 2.5 * l.radius(l.s_mid);
      l.e1 = Vec3(0, 0, 1).cross(l.dir).normalized();
      l.e2 = l.dir.cross(l.e1);
    }
    box_lo = Vec3(-0.65, -0.88, -0.12);
    box_hi = Vec3(0.65, 0.42, 0.13);
  }

  double sdf(const Vec3& p) const {
    double f = sd_ellipsoid(p, torso_c, torso_r);
    f = smin(f, sd_capsule(p, neck_a, neck_b, neck_r), k_body);
    f = smin(f, sd_ellipsoid(p, head_c, head_r), k_body);
    for (const Limb& l : limbs) {
      // Cheap bound: skip far limbs (the smooth-min only matters within k of the minimum).
      const double bound = sd_capsule(p, l.start, l.tip(), l.r0);
      if (bound > f + k_limb) continue;
      f = smin(f, sd_round_cone(p, l.start, l.tip(), l.r0, l.r1), k_limb);
    }
    return f;
  }
};

constexpr double kDesignHeight = 1.2;
constexpr double kScale = 1.0 / kDesignHeight;
// Rest surface area in design units (measured on a 50K-vertex mesh); sets the edge length.
constexpr double kDesignArea = 0.88;

const Model& model() {
  static const Model m;
  return m;
}

// Bumps: a fixed layout, independent of pose and resolution. Centres are projected onto the
// rest surface.
std::vector<Bump> make_bumps(const Model& m) {
  const detail::ImplicitFunction f = [&m](const Vec3& p) { return m.sdf(p); };
  std::vector<Bump> bumps;
  std::mt19937 gen(20160601u);
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  // Limbs: five bumps each along the free part of the limb, spiralling around it.
  for (std::size_t li = 0; li < m.limbs.size(); ++li) {
    const Limb& l = m.limbs[li];
    for (int i = 0; i < 5; ++i) {
      const double s = l.length * (0.30 + 0.135 * i);
      const double az = golden * (5.0 * static_cast<double>(li) + i) + 0.7;
      const Vec3 radial = std::cos(az) * l.e1 + std::sin(az) * l.e2;
      const double r = l.radius(s);
      const Vec3 c = detail::project_to_implicit(f, l.at(s) + r * radial, 1e-5);
      bumps.push_back({c, 0.9 * r, r, 0.75 + 0.5 * uniform01(gen)});
    }
  }
  // Head: nose and two ears.
  bumps.push_back({detail::project_to_implicit(f, m.head_c + Vec3(0, -0.01, 0.08), 1e-5), 0.03, 0.07, 1.6});
  for (double sx : {1.0, -1.0})
    bumps.push_back({detail::project_to_implicit(f, m.head_c + Vec3(sx * 0.07, 0.005, -0.005), 1e-5), 0.025, 0.07, 1.2});
  // Torso: ten bumps on the front and back, away from the limb and neck junctions.
  int placed = 0;
  for (int attempt = 0; attempt < 2000 && placed < 10; ++attempt) {
    const double u = uniform01(gen), v = uniform01(gen), w = uniform01(gen);
    const double y = -0.11 + 0.2 * u;  // torso-relative height
    const double az = 2.0 * kPi * v;
    const Vec3 dir(m.torso_r.x() * std::cos(az), y, m.torso_r.z() * std::sin(az));
    const Vec3 c = detail::project_to_implicit(f, m.torso_c + dir, 1e-5);
    const double R = 0.032 + 0.012 * w;
    bool ok = true;
    for (const Limb& l : m.limbs)  // the part of the limb outside the torso
      if (sd_capsule(c, l.at(0.1), l.tip(), l.r0) < R + 0.01) ok = false;
    if (sd_capsule(c, m.neck_a, m.neck_b, m.neck_r) < R + 0.01) ok = false;
    for (const Bump& b : bumps)
      if ((b.center - c).norm() < b.radius + R + 0.01) ok = false;
    if (!ok) continue;
    bumps.push_back({c, R, m.torso_r.z(), 0.75 + 0.5 * uniform01(gen)});
    ++placed;
  }
  return bumps;
}

// ---------------------------------------------------------------------------------------------
// Rest mesh per resolution (cached).

struct RestMesh {
  Eigen::MatrixXd V;  // design units, no bumps
  Eigen::MatrixXd N;  // unit outward normals of the smooth rest surface
  Eigen::MatrixXi F;
  std::vector<int> part;        // -1 body, else limb index
  std::vector<double> w_root;   // root-joint rotation weight (0..1)
  std::vector<double> w_mid;    // middle-joint rotation weight (0..1)
};

std::shared_ptr<const RestMesh> build_rest_mesh(int level_target) {
  const Model& m = model();
  const detail::ImplicitFunction f = [&m](const Vec3& p) { return m.sdf(p); };
  auto rest = std::make_shared<RestMesh>();

  // Edge length for the vertex budget: n ~ 2 A / (sqrt(3) e^2) for equilateral triangles,
  // corrected by the measured vertex density of the remesher's output (its edges come out
  // somewhat shorter than the target).
  const double kDensity = 1.153;
  const double e = std::sqrt(2.0 * kDesignArea * kDensity / (std::sqrt(3.0) * level_target));
  detail::ImplicitMeshingOptions mo;
  mo.edge_length = e;
  mo.grid_spacing = std::min(2.0 * e, 0.013);  // resolves the thinnest limb (radius 0.027)
  mo.remesh_iterations = 6;
  mo.quality_rounds = 3;
  detail::mesh_implicit_surface(f, m.box_lo, m.box_hi, mo, rest->V, rest->F);

  const Eigen::Index n = rest->V.rows();
  rest->N.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    rest->N.row(i) = detail::implicit_normal(f, rest->V.row(i).transpose(), 1e-5).transpose();

  // Part labels: flood fill from each limb tip over vertices beyond a cut plane through the
  // limb stump and near its axis. The blend zones start beyond the cut, so every vertex with a
  // non-zero joint weight is labelled by the region growing, never by the distance test alone.
  rest->part.assign(static_cast<std::size_t>(n), -1);
  rest->w_root.assign(static_cast<std::size_t>(n), 0.0);
  rest->w_mid.assign(static_cast<std::size_t>(n), 0.0);
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
  for (Eigen::Index t = 0; t < rest->F.rows(); ++t)
    for (int c = 0; c < 3; ++c) {
      const int a = rest->F(t, c), b = rest->F(t, (c + 1) % 3);
      adj[static_cast<std::size_t>(a)].push_back(b);
      adj[static_cast<std::size_t>(b)].push_back(a);
    }
  for (std::size_t li = 0; li < m.limbs.size(); ++li) {
    const Limb& l = m.limbs[li];
    const double s_cut = l.s_root - l.a_root - 0.01;
    std::vector<char> cand(static_cast<std::size_t>(n), 0);
    int seed = -1;
    double best = -1e300;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Vec3 q = rest->V.row(i).transpose() - l.start;
      const double s = q.dot(l.dir);
      const double dist = (q - s * l.dir).norm();
      if (s > s_cut && dist < 2.5 * l.r0) {
        cand[static_cast<std::size_t>(i)] = 1;
        if (s > best) {
          best = s;
          seed = static_cast<int>(i);
        }
      }
    }
    if (seed < 0) throw std::logic_error("articulated_shape: limb not found in the rest mesh");
    std::vector<int> stack{seed};
    rest->part[static_cast<std::size_t>(seed)] = static_cast<int>(li);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int u : adj[static_cast<std::size_t>(v)]) {
        if (!cand[static_cast<std::size_t>(u)] || rest->part[static_cast<std::size_t>(u)] >= 0) continue;
        rest->part[static_cast<std::size_t>(u)] = static_cast<int>(li);
        stack.push_back(u);
      }
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const int li = rest->part[static_cast<std::size_t>(i)];
    if (li < 0) continue;
    const Limb& l = m.limbs[static_cast<std::size_t>(li)];
    const double s = (rest->V.row(i).transpose() - l.start).dot(l.dir);
    rest->w_root[static_cast<std::size_t>(i)] = smoothstep01((s - l.s_root + l.a_root) / (2.0 * l.a_root));
    rest->w_mid[static_cast<std::size_t>(i)] = smoothstep01((s - l.s_mid + l.a_mid) / (2.0 * l.a_mid));
  }
  // Invariant: inside a limb's moving range (s beyond the start of the root blend zone) the
  // surface is that limb's tube and nothing else, and all of it is labelled.
  for (Eigen::Index i = 0; i < n; ++i)
    for (std::size_t li = 0; li < m.limbs.size(); ++li) {
      const Limb& l = m.limbs[li];
      const Vec3 q = rest->V.row(i).transpose() - l.start;
      const double s = q.dot(l.dir);
      if (s <= l.s_root - l.a_root) continue;
      const double dist = (q - s * l.dir).norm();
      const bool labelled = rest->part[static_cast<std::size_t>(i)] == static_cast<int>(li);
      const bool on_tube = dist < 1.2 * l.radius(s) || s > l.length;
      if (labelled != on_tube && dist < 3.0 * l.r0)
        throw std::logic_error("articulated_shape: limb segmentation failed");
    }
  return rest;
}

std::mutex g_cache_mutex;
std::map<int, std::shared_ptr<const RestMesh>> g_cache;

std::shared_ptr<const RestMesh> rest_mesh(int level_target) {
  std::lock_guard<std::mutex> lock(g_cache_mutex);
  auto it = g_cache.find(level_target);
  if (it != g_cache.end()) return it->second;
  auto rest = build_rest_mesh(level_target);
  if (g_cache.size() >= 8) g_cache.erase(g_cache.begin());
  g_cache.emplace(level_target, rest);
  return rest;
}

const std::vector<Bump>& bumps() {
  static const std::vector<Bump> b = make_bumps(model());
  return b;
}

// ---------------------------------------------------------------------------------------------
// Poses.

struct JointPose {
  Vec3 axis = Vec3::UnitZ();
  double angle = 0.0;  // radians at bend = 1
};
struct LimbPose {
  JointPose root, mid;
};
using Pose = std::array<LimbPose, 4>;

Eigen::Matrix3d rotation(const Vec3& axis, double angle) { return Eigen::AngleAxisd(angle, axis).toRotationMatrix(); }

struct Segment {
  Vec3 a, b;
  double r;  // max radius along the segment
};

double segment_distance(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  // Closest points between two segments (Ericson, Real-Time Collision Detection, 5.1.9).
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s, t;
  const double eps = 1e-14;
  if (a <= eps && e <= eps) return r.norm();
  if (a <= eps) {
    s = 0.0;
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      t = 0.0;
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > eps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

// Stump (fixed), upper and lower segments of a posed limb.
std::array<Segment, 3> limb_segments(const Limb& l, const LimbPose& lp, double bend) {
  const Vec3 cr = l.at(l.s_root), cm = l.at(l.s_mid);
  const Eigen::Matrix3d Rr = rotation(lp.root.axis, bend * lp.root.angle);
  const Eigen::Matrix3d Rm = rotation(lp.mid.axis, bend * lp.mid.angle);
  const Vec3 cm_p = cr + Rr * (cm - cr);
  const Vec3 tip_p = cr + Rr * (cm + Rm * (l.tip() - cm) - cr);
  return {Segment{l.start, cr, l.r0}, Segment{cr, cm_p, l.radius(l.s_root)}, Segment{cm_p, tip_p, l.radius(l.s_mid)}};
}

// True when every moving limb part keeps a clearance from the body and from the other limbs.
bool pose_is_clear(const Model& m, const Pose& pose, double bend, double radius_factor) {
  constexpr double kMargin = 0.03;  // design units
  std::array<std::array<Segment, 3>, 4> seg;
  for (std::size_t li = 0; li < 4; ++li) seg[li] = limb_segments(m.limbs[li], pose[li], bend);
  auto body_distance = [&](const Vec3& p) {
    double d = sd_ellipsoid(p, m.torso_c, m.torso_r);
    d = std::min(d, sd_capsule(p, m.neck_a, m.neck_b, m.neck_r));
    d = std::min(d, sd_ellipsoid(p, m.head_c, m.head_r));
    return d;
  };
  for (std::size_t li = 0; li < 4; ++li) {
    // Moving parts against the body (sampled) and against the own stump (lower part only).
    for (int k = 1; k <= 2; ++k) {
      const Segment& s = seg[li][static_cast<std::size_t>(k)];
      const int samples = 24;
      for (int i = 0; i <= samples; ++i) {
        const Vec3 p = s.a + (s.b - s.a) * (static_cast<double>(i) / samples);
        if (body_distance(p) < radius_factor * s.r + kMargin) return false;
      }
    }
    const Segment& lower = seg[li][2];
    const Segment& stump = seg[li][0];
    if (segment_distance(lower.a, lower.b, stump.a, stump.b) < radius_factor * (lower.r + stump.r) + kMargin)
      return false;
    // Against the other limbs (all three segments, except stump against stump).
    for (std::size_t lj = li + 1; lj < 4; ++lj)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          if (a == 0 && b == 0) continue;
          const Segment& s = seg[li][static_cast<std::size_t>(a)];
          const Segment& t = seg[lj][static_cast<std::size_t>(b)];
          if (segment_distance(s.a, s.b, t.a, t.b) < radius_factor * (s.r + t.r) + kMargin) return false;
        }
  }
  return true;
}

Pose draw_pose(const Model& m, std::uint32_t seed, double bend, double bump_height) {
  Pose pose{};
  if (seed == 0) return pose;
  std::seed_seq seq{seed, 0x9e3779b9u, 0x85ebca6bu};
  std::mt19937 gen(seq);
  const double radius_factor = 1.0 + std::max(0.0, bump_height) + 0.15;
  // Bends at which the pose must be clear (pose(seed, bend) is a continuous family in bend).
  std::vector<double> checks{0.25, 0.5, 0.75, 1.0};
  if (bend > 1.0) checks.push_back(bend);
  double amplitude = 1.0;
  for (int attempt = 0; attempt < 2000; ++attempt) {
    if (attempt > 0 && attempt % 100 == 0) amplitude *= 0.85;
    for (std::size_t li = 0; li < 4; ++li) {
      const Limb& l = m.limbs[li];
      auto joint = [&](double max_deg) {
        JointPose j;
        const double az = 2.0 * kPi * uniform01(gen);
        j.axis = std::cos(az) * l.e1 + std::sin(az) * l.e2;
        j.angle = amplitude * (0.3 + 0.7 * uniform01(gen)) * max_deg * kPi / 180.0;
        return j;
      };
      pose[li].root = joint(l.max_root_deg);
      pose[li].mid = joint(l.max_mid_deg);
    }
    bool ok = true;
    for (double b : checks)
      if (!pose_is_clear(m, pose, b, radius_factor)) {
        ok = false;
        break;
      }
    if (ok) return pose;
  }
  return Pose{};  // not reached in practice: fall back to the rest pose
}

}  // namespace

namespace detail {

int articulated_shape_level_target(int target_vertices) {
  const int t = std::clamp(target_vertices, kMinTargetVertices, kMaxTargetVertices);
  const double level = std::round(8.0 * std::log2(static_cast<double>(t) / 1000.0));
  return static_cast<int>(std::lround(1000.0 * std::exp2(level / 8.0)));
}

std::vector<int> articulated_shape_part_labels(const ArticulatedShapeOptions& options) {
  return rest_mesh(articulated_shape_level_target(options.target_vertices))->part;
}

int articulated_shape_bump_count() { return static_cast<int>(bumps().size()); }

void clear_articulated_shape_cache() {
  std::lock_guard<std::mutex> lock(g_cache_mutex);
  g_cache.clear();
}

}  // namespace detail

void articulated_shape(const ArticulatedShapeOptions& options, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  const Model& m = model();
  const auto rest = rest_mesh(detail::articulated_shape_level_target(options.target_vertices));
  const std::vector<Bump>& bs = bumps();
  const double bend = std::max(0.0, options.bend);
  const Pose pose = draw_pose(m, options.pose_seed, bend, options.bump_height);

  std::array<Eigen::Vector3d, 4> c_root, c_mid;
  for (std::size_t li = 0; li < 4; ++li) {
    c_root[li] = m.limbs[li].at(m.limbs[li].s_root);
    c_mid[li] = m.limbs[li].at(m.limbs[li].s_mid);
  }

  const Eigen::Index n = rest->V.rows();
  V.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    Vec3 p = rest->V.row(i).transpose();
    // Bumps (rest pose, along the smooth rest normal).
    double disp = 0.0;
    for (const Bump& b : bs) {
      const double d2 = (p - b.center).squaredNorm() / (b.radius * b.radius);
      if (d2 >= 1.0) continue;
      const double k = 1.0 - d2;
      disp += options.bump_height * b.local_size * b.amplitude * k * k * k;
    }
    p += disp * rest->N.row(i).transpose();
    // Skinning: middle joint in rest coordinates, then the root joint.
    const int li = rest->part[static_cast<std::size_t>(i)];
    if (li >= 0 && options.pose_seed != 0 && bend > 0.0) {
      const std::size_t l = static_cast<std::size_t>(li);
      const double wm = rest->w_mid[static_cast<std::size_t>(i)], wr = rest->w_root[static_cast<std::size_t>(i)];
      if (wm > 0.0) p = c_mid[l] + rotation(pose[l].mid.axis, wm * bend * pose[l].mid.angle) * (p - c_mid[l]);
      if (wr > 0.0) p = c_root[l] + rotation(pose[l].root.axis, wr * bend * pose[l].root.angle) * (p - c_root[l]);
    }
    V.row(i) = (kScale * p).transpose();
  }
  F = rest->F;
}

}  // namespace unfold::example
