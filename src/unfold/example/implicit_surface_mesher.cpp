// Implicit surface -> good triangle mesh: marching tetrahedra on a regular grid (Kuhn
// decomposition, so the polygonization is closed and manifold by construction), CGAL isotropic
// remeshing with vertices projected onto the implicit surface, then a small quality pass
// (minimum-angle edge flips and projected tangential smoothing that never lowers the local
// minimum angle). Everything is sequential and index-ordered, hence deterministic.
#include "unfold/example/implicit_surface_mesher.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <Eigen/Geometry>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace unfold::example::detail {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using CgalMesh = CGAL::Surface_mesh<Point3>;

using Vec3 = Eigen::Vector3d;
using Tri = std::array<int, 3>;

// ---------------------------------------------------------------------------------------------
// Marching tetrahedra.

void marching_tetrahedra(const ImplicitFunction& f, const Vec3& lo, const Vec3& hi, double h,
                         std::vector<Vec3>& verts, std::vector<Tri>& tris) {
  const int nx = std::max(2, static_cast<int>(std::ceil((hi.x() - lo.x()) / h)) + 1);
  const int ny = std::max(2, static_cast<int>(std::ceil((hi.y() - lo.y()) / h)) + 1);
  const int nz = std::max(2, static_cast<int>(std::ceil((hi.z() - lo.z()) / h)) + 1);
  const std::int64_t n_points = static_cast<std::int64_t>(nx) * ny * nz;
  auto id = [&](int i, int j, int k) { return (static_cast<std::int64_t>(k) * ny + j) * nx + i; };
  auto pos = [&](std::int64_t q) {
    const std::int64_t i = q % nx, j = (q / nx) % ny, k = q / (static_cast<std::int64_t>(nx) * ny);
    return Vec3(lo.x() + h * static_cast<double>(i), lo.y() + h * static_cast<double>(j),
                lo.z() + h * static_cast<double>(k));
  };

  std::vector<double> val(static_cast<std::size_t>(n_points));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::int64_t q = id(i, j, k);
        double v = f(pos(q));
        if (v == 0.0) v = 1e-300;  // no grid point exactly on the surface
        val[static_cast<std::size_t>(q)] = v;
      }

  std::unordered_map<std::uint64_t, int> edge_vertex;
  edge_vertex.reserve(static_cast<std::size_t>(n_points / 8 + 1024));
  auto vertex_on_edge = [&](std::int64_t a, std::int64_t b) {
    if (a > b) std::swap(a, b);
    const std::uint64_t key = static_cast<std::uint64_t>(a) * static_cast<std::uint64_t>(n_points) +
                              static_cast<std::uint64_t>(b);
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const double fa = val[static_cast<std::size_t>(a)], fb = val[static_cast<std::size_t>(b)];
    double t = fa / (fa - fb);
    t = std::clamp(t, 0.02, 0.98);
    verts.push_back((1.0 - t) * pos(a) + t * pos(b));
    const int vid = static_cast<int>(verts.size()) - 1;
    edge_vertex.emplace(key, vid);
    return vid;
  };

  // Kuhn decomposition of the cube into 6 tets along the main diagonal.
  static const int kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  static const bool kOdd[6] = {false, true, true, false, false, true};
  // For a single vertex i separated from the others: (i, j, k, l) an even permutation.
  static const int kSingle[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  auto parity_even = [](const int p[4]) {
    int inv = 0;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        if (p[a] > p[b]) ++inv;
    return inv % 2 == 0;
  };

  const std::int64_t step[3] = {1, nx, static_cast<std::int64_t>(nx) * ny};
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const std::int64_t base = id(i, j, k);
        // Quick reject: all eight corners on the same side.
        int n_in = 0;
        for (int c = 0; c < 8; ++c) {
          const std::int64_t q = base + ((c & 1) ? step[0] : 0) + ((c & 2) ? step[1] : 0) + ((c & 4) ? step[2] : 0);
          if (val[static_cast<std::size_t>(q)] < 0.0) ++n_in;
        }
        if (n_in == 0 || n_in == 8) continue;
        for (int t = 0; t < 6; ++t) {
          std::int64_t tv[4];
          tv[0] = base;
          tv[1] = tv[0] + step[kPerm[t][0]];
          tv[2] = tv[1] + step[kPerm[t][1]];
          tv[3] = tv[2] + step[kPerm[t][2]];
          if (kOdd[t]) std::swap(tv[2], tv[3]);  // positively oriented local order
          bool in[4];
          int cnt = 0;
          for (int a = 0; a < 4; ++a) {
            in[a] = val[static_cast<std::size_t>(tv[a])] < 0.0;
            cnt += in[a] ? 1 : 0;
          }
          if (cnt == 0 || cnt == 4) continue;
          if (cnt == 1 || cnt == 3) {
            int s = -1;
            for (int a = 0; a < 4; ++a)
              if (in[a] == (cnt == 1)) s = a;
            const int* o = kSingle[s];
            const int e0 = vertex_on_edge(tv[s], tv[o[0]]);
            const int e1 = vertex_on_edge(tv[s], tv[o[1]]);
            const int e2 = vertex_on_edge(tv[s], tv[o[2]]);
            if (cnt == 1)
              tris.push_back({e0, e1, e2});
            else
              tris.push_back({e0, e2, e1});
          } else {
            int p[4], ni = 0, no = 2;
            for (int a = 0; a < 4; ++a) {
              if (in[a])
                p[ni++] = a;
              else
                p[no++] = a;
            }
            if (!parity_even(p)) std::swap(p[2], p[3]);
            const int ii = p[0], jj = p[1], kk = p[2], ll = p[3];
            const int eik = vertex_on_edge(tv[ii], tv[kk]);
            const int eil = vertex_on_edge(tv[ii], tv[ll]);
            const int ejl = vertex_on_edge(tv[jj], tv[ll]);
            const int ejk = vertex_on_edge(tv[jj], tv[kk]);
            tris.push_back({eik, eil, ejl});
            tris.push_back({eik, ejl, ejk});
          }
        }
      }
}

// Keeps the connected component with the most faces, renumbering vertices in first-use order.
void keep_largest_component(std::vector<Vec3>& verts, std::vector<Tri>& tris) {
  const int nf = static_cast<int>(tris.size());
  std::vector<std::vector<int>> vf(verts.size());
  for (int t = 0; t < nf; ++t)
    for (int c = 0; c < 3; ++c) vf[static_cast<std::size_t>(tris[static_cast<std::size_t>(t)][c])].push_back(t);
  std::vector<int> comp(static_cast<std::size_t>(nf), -1);
  int best = -1, best_size = 0, n_comp = 0;
  std::vector<int> stack;
  for (int s = 0; s < nf; ++s) {
    if (comp[static_cast<std::size_t>(s)] >= 0) continue;
    int size = 0;
    stack.push_back(s);
    comp[static_cast<std::size_t>(s)] = n_comp;
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      ++size;
      for (int c = 0; c < 3; ++c)
        for (int u : vf[static_cast<std::size_t>(tris[static_cast<std::size_t>(t)][c])])
          if (comp[static_cast<std::size_t>(u)] < 0) {
            comp[static_cast<std::size_t>(u)] = n_comp;
            stack.push_back(u);
          }
    }
    if (size > best_size) {
      best_size = size;
      best = n_comp;
    }
    ++n_comp;
  }
  if (n_comp <= 1) return;
  std::vector<int> remap(verts.size(), -1);
  std::vector<Vec3> nv;
  std::vector<Tri> nt;
  for (int t = 0; t < nf; ++t) {
    if (comp[static_cast<std::size_t>(t)] != best) continue;
    Tri tri = tris[static_cast<std::size_t>(t)];
    for (int c = 0; c < 3; ++c) {
      int& r = remap[static_cast<std::size_t>(tri[c])];
      if (r < 0) {
        r = static_cast<int>(nv.size());
        nv.push_back(verts[static_cast<std::size_t>(tri[c])]);
      }
      tri[c] = r;
    }
    nt.push_back(tri);
  }
  verts.swap(nv);
  tris.swap(nt);
}

// ---------------------------------------------------------------------------------------------
// Geometry helpers.

double min_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  auto ang = [](const Vec3& p, const Vec3& q, const Vec3& r) {
    const Vec3 u = q - p, v = r - p;
    return std::atan2(u.cross(v).norm(), u.dot(v));
  };
  return std::min({ang(a, b, c), ang(b, c, a), ang(c, a, b)});
}

Vec3 tri_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return (b - a).cross(c - a); }

struct ProjectFunctor {
  const CgalMesh* mesh;
  const ImplicitFunction* f;
  double step;
  Point3 operator()(CgalMesh::Vertex_index v) const {
    const Point3& p = mesh->point(v);
    const Vec3 q = project_to_implicit(*f, Vec3(p.x(), p.y(), p.z()), step);
    return Point3(q.x(), q.y(), q.z());
  }
};

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// ---------------------------------------------------------------------------------------------
// Quality pass on an indexed mesh.

class QualityImprover {
 public:
  QualityImprover(std::vector<Vec3>& v, std::vector<Tri>& t, const ImplicitFunction& f, double step)
      : v_(v), t_(t), f_(f), step_(step) {}

  void run(int rounds, double threshold) {
    for (int r = 0; r < rounds; ++r) {
      double worst = M_PI;
      for (const Tri& t : t_)
        worst = std::min(worst, min_angle(v_[static_cast<std::size_t>(t[0])], v_[static_cast<std::size_t>(t[1])],
                                          v_[static_cast<std::size_t>(t[2])]));
      if (worst >= threshold) break;
      const int flips = flip_pass();
      const int moves = smooth_pass();
      if (flips == 0 && moves == 0) break;
    }
  }

 private:
  std::vector<Vec3>& v_;
  std::vector<Tri>& t_;
  const ImplicitFunction& f_;
  double step_;

  // Flips an edge when that raises the smaller minimum angle of its two triangles.
  int flip_pass() {
    std::unordered_map<std::uint64_t, std::array<int, 2>> ef;
    ef.reserve(t_.size() * 2);
    std::vector<int> valence(v_.size(), 0);
    for (int t = 0; t < static_cast<int>(t_.size()); ++t)
      for (int c = 0; c < 3; ++c) {
        const int a = t_[static_cast<std::size_t>(t)][c], b = t_[static_cast<std::size_t>(t)][(c + 1) % 3];
        auto [it, inserted] = ef.try_emplace(edge_key(a, b), std::array<int, 2>{t, -1});
        if (!inserted) it->second[1] = t;
        if (a < b) {
          ++valence[static_cast<std::size_t>(a)];
          ++valence[static_cast<std::size_t>(b)];
        }
      }
    int flips = 0;
    const int max_flips = 4 * static_cast<int>(t_.size());
    const double kMaxNormalTurn = std::cos(25.0 * M_PI / 180.0);
    // Visit triangles in index order; for each, consider its three edges.
    for (int t0 = 0; t0 < static_cast<int>(t_.size()); ++t0) {
      for (int c = 0; c < 3; ++c) {
        if (flips >= max_flips) return flips;
        Tri& A = t_[static_cast<std::size_t>(t0)];
        const int a = A[c], b = A[(c + 1) % 3], cc = A[(c + 2) % 3];
        auto it = ef.find(edge_key(a, b));
        if (it == ef.end()) continue;
        const int t1 = it->second[0] == t0 ? it->second[1] : it->second[0];
        if (t1 < 0) continue;
        Tri& B = t_[static_cast<std::size_t>(t1)];
        int d = -1;
        for (int k = 0; k < 3; ++k)
          if (B[k] != a && B[k] != b) d = B[k];
        if (d < 0 || d == cc) continue;
        if (ef.count(edge_key(cc, d))) continue;  // would create a duplicate edge
        if (valence[static_cast<std::size_t>(a)] <= 4 || valence[static_cast<std::size_t>(b)] <= 4) continue;
        const Vec3 &pa = v_[static_cast<std::size_t>(a)], &pb = v_[static_cast<std::size_t>(b)],
                   &pc = v_[static_cast<std::size_t>(cc)], &pd = v_[static_cast<std::size_t>(d)];
        const double old_q = std::min(min_angle(pa, pb, pc), min_angle(pb, pa, pd));
        const double new_q = std::min(min_angle(pa, pd, pc), min_angle(pd, pb, pc));
        if (new_q <= old_q + 1e-3) continue;
        const Vec3 n0 = tri_normal(pa, pb, pc), n1 = tri_normal(pb, pa, pd);
        const Vec3 m0 = tri_normal(pa, pd, pc), m1 = tri_normal(pd, pb, pc);
        if (n0.norm() == 0 || n1.norm() == 0 || m0.norm() == 0 || m1.norm() == 0) continue;
        if (n0.normalized().dot(n1.normalized()) < kMaxNormalTurn) continue;  // sharp crease: keep
        const Vec3 navg = (n0.normalized() + n1.normalized()).normalized();
        if (m0.normalized().dot(navg) < kMaxNormalTurn || m1.normalized().dot(navg) < kMaxNormalTurn) continue;
        // Flip: (a,b,c),(b,a,d) -> (a,d,c),(d,b,c).
        ef.erase(it);
        A = {a, d, cc};
        B = {d, b, cc};
        ef.emplace(edge_key(cc, d), std::array<int, 2>{t0, t1});
        auto replace = [&](int p, int q, int from, int to) {
          auto& e = ef[edge_key(p, q)];
          if (e[0] == from)
            e[0] = to;
          else if (e[1] == from)
            e[1] = to;
        };
        // Edge (a,d) moved from t1 to t0; edge (b,c) moved from t0 to t1.
        replace(a, d, t1, t0);
        replace(b, cc, t0, t1);
        --valence[static_cast<std::size_t>(a)];
        --valence[static_cast<std::size_t>(b)];
        ++valence[static_cast<std::size_t>(cc)];
        ++valence[static_cast<std::size_t>(d)];
        ++flips;
        c = -1;  // re-examine the new triangle t0 from its first edge
      }
    }
    return flips;
  }

  // Moves each vertex towards the area-weighted centroid of its ring (in the tangent plane, then
  // projected onto the surface) when that does not lower the minimum angle around it.
  int smooth_pass() {
    std::vector<std::vector<int>> vf(v_.size());
    for (int t = 0; t < static_cast<int>(t_.size()); ++t)
      for (int c = 0; c < 3; ++c) vf[static_cast<std::size_t>(t_[static_cast<std::size_t>(t)][c])].push_back(t);
    int moves = 0;
    for (int vi = 0; vi < static_cast<int>(v_.size()); ++vi) {
      const auto& ring = vf[static_cast<std::size_t>(vi)];
      if (ring.empty()) continue;
      const Vec3 p = v_[static_cast<std::size_t>(vi)];
      double old_q = M_PI;
      Vec3 centroid = Vec3::Zero(), normal = Vec3::Zero();
      double area = 0;
      for (int t : ring) {
        const Tri& T = t_[static_cast<std::size_t>(t)];
        const Vec3 &a = v_[static_cast<std::size_t>(T[0])], &b = v_[static_cast<std::size_t>(T[1])],
                   &c = v_[static_cast<std::size_t>(T[2])];
        old_q = std::min(old_q, min_angle(a, b, c));
        const Vec3 n = tri_normal(a, b, c);
        const double ar = n.norm();
        centroid += ar * (a + b + c) / 3.0;
        normal += n;
        area += ar;
      }
      if (old_q > 35.0 * M_PI / 180.0 || area <= 0 || normal.norm() == 0) continue;
      centroid /= area;
      normal.normalize();
      Vec3 target = centroid - normal * normal.dot(centroid - p);
      target = project_to_implicit(f_, target, step_);
      double new_q = M_PI;
      bool ok = true;
      for (int t : ring) {
        const Tri& T = t_[static_cast<std::size_t>(t)];
        Vec3 q[3], o[3];
        for (int c = 0; c < 3; ++c) {
          o[c] = v_[static_cast<std::size_t>(T[c])];
          q[c] = T[c] == vi ? target : o[c];
        }
        const Vec3 nn = tri_normal(q[0], q[1], q[2]), no = tri_normal(o[0], o[1], o[2]);
        if (nn.dot(no) <= 0.5 * nn.norm() * no.norm()) ok = false;
        new_q = std::min(new_q, min_angle(q[0], q[1], q[2]));
      }
      if (!ok || new_q <= old_q + 1e-4) continue;
      v_[static_cast<std::size_t>(vi)] = target;
      ++moves;
    }
    return moves;
  }
};

}  // namespace

Vec3 implicit_normal(const ImplicitFunction& f, const Vec3& p, double step) {
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    Vec3 e = Vec3::Zero();
    e[a] = step;
    g[a] = (f(p + e) - f(p - e)) / (2.0 * step);
  }
  const double n = g.norm();
  return n > 0 ? Vec3(g / n) : Vec3(0, 0, 1);
}

Vec3 project_to_implicit(const ImplicitFunction& f, const Vec3& p, double step) {
  // Newton steps along the gradient; the gradient is re-evaluated only every third step
  // (chord method), which converges as fast here since it barely changes near the surface.
  Vec3 q = p, g = Vec3::Zero();
  for (int it = 0; it < 8; ++it) {
    const double v = f(q);
    if (std::abs(v) < 1e-12) break;
    if (it % 3 == 0) {
      for (int a = 0; a < 3; ++a) {
        Vec3 e = Vec3::Zero();
        e[a] = step;
        g[a] = (f(q + e) - f(q - e)) / (2.0 * step);
      }
    }
    const double g2 = g.squaredNorm();
    if (g2 < 1e-24) break;
    q -= (v / g2) * g;
  }
  return q;
}

void mesh_implicit_surface(const ImplicitFunction& f, const Vec3& lo, const Vec3& hi,
                           const ImplicitMeshingOptions& options, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  std::vector<Vec3> verts;
  std::vector<Tri> tris;
  double h = options.grid_spacing;
  // Polygonize; when the grid is too coarse to resolve the topology (more than one component or
  // a wrong Euler characteristic), refine it.
  for (int attempt = 0;; ++attempt) {
    verts.clear();
    tris.clear();
    marching_tetrahedra(f, lo, hi, h, verts, tris);
    const std::size_t n_before = tris.size();
    keep_largest_component(verts, tris);
    if (tris.empty()) throw std::runtime_error("mesh_implicit_surface: empty level set");
    const bool one_piece = tris.size() == n_before;
    const long chi = static_cast<long>(verts.size()) - static_cast<long>(tris.size()) * 3 / 2 + static_cast<long>(tris.size());
    if (options.expected_euler_characteristic == 0 || (one_piece && chi == options.expected_euler_characteristic)) break;
    if (attempt == 3) throw std::runtime_error("mesh_implicit_surface: could not resolve the topology of the level set");
    h *= 0.7;
  }

  const double step = 1e-3 * options.edge_length;
  CgalMesh mesh;
  mesh.reserve(static_cast<CgalMesh::size_type>(verts.size()), static_cast<CgalMesh::size_type>(verts.size() + tris.size()),
               static_cast<CgalMesh::size_type>(tris.size()));
  std::vector<CgalMesh::Vertex_index> vh;
  vh.reserve(verts.size());
  for (const Vec3& p : verts) {
    const Vec3 q = project_to_implicit(f, p, step);
    vh.push_back(mesh.add_vertex(Point3(q.x(), q.y(), q.z())));
  }
  for (const Tri& t : tris) {
    const auto fh = mesh.add_face(vh[static_cast<std::size_t>(t[0])], vh[static_cast<std::size_t>(t[1])],
                                  vh[static_cast<std::size_t>(t[2])]);
    if (fh == CgalMesh::null_face()) throw std::runtime_error("mesh_implicit_surface: non-manifold polygonization");
  }

  namespace PMP = CGAL::Polygon_mesh_processing;
  ProjectFunctor proj{&mesh, &f, step};
  PMP::isotropic_remeshing(faces(mesh), options.edge_length, mesh,
                           CGAL::parameters::number_of_iterations(static_cast<unsigned>(options.remesh_iterations))
                               .number_of_relaxation_steps(2)
                               .projection_functor(proj));
  mesh.collect_garbage();

  verts.clear();
  tris.clear();
  verts.reserve(mesh.number_of_vertices());
  for (auto v : mesh.vertices()) {
    const Point3& p = mesh.point(v);
    verts.emplace_back(p.x(), p.y(), p.z());
  }
  for (auto fc : mesh.faces()) {
    Tri t{};
    int c = 0;
    for (auto v : vertices_around_face(mesh.halfedge(fc), mesh)) t[c++] = static_cast<int>(v.idx());
    tris.push_back(t);
  }

  QualityImprover(verts, tris, f, step).run(options.quality_rounds, options.quality_min_angle_deg * M_PI / 180.0);

  V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (std::size_t i = 0; i < verts.size(); ++i) V.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t i = 0; i < tris.size(); ++i)
    F.row(static_cast<Eigen::Index>(i)) << tris[i][0], tris[i][1], tris[i][2];
}

}  // namespace unfold::example::detail
