#include "unfold/tet/tetrahedralize.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <numeric>
#include <sstream>

#include "unfold/common/coordinate_range.hpp"
#include "unfold/common/error.hpp"
#include "unfold/common/timing.hpp"
#include "unfold/common/incidence.hpp"
#include "unfold/io/surface_check.hpp"
#include "unfold/tet/self_intersections.hpp"
#include "unfold/tet/tetgen_process.hpp"
#include "unfold/tet/winding_number.hpp"

namespace unfold::tet {
namespace {

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------------
// Surface topology

struct EdgeStats {
  int boundary = 0;     // undirected edges used by one face
  int nonmanifold = 0;  // undirected edges used by more than two faces
};

EdgeStats edge_stats(const Eigen::MatrixXi& F) {
  EdgeStats s;
  for (const FaceEdge& e : face_edges(F)) {
    s.boundary += e.faces == 1;
    s.nonmanifold += e.faces > 2;
  }
  return s;
}

std::array<int, 3> sorted_face(int a, int b, int c) {
  std::array<int, 3> t{a, b, c};
  std::sort(t.begin(), t.end());
  return t;
}

Eigen::MatrixXi to_matrix(const std::vector<std::array<int, 3>>& faces) {
  Eigen::MatrixXi F(faces.size(), 3);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int j = 0; j < 3; ++j) F(f, j) = faces[f][j];
  return F;
}

// Drops faces that repeat a vertex index. With `dedupe`, also faces that repeat another face's
// vertex set: a pair of opposite orientation is a zero-thickness sheet and both go, a repeat of
// the same orientation goes. Returns the number of faces dropped.
int drop_bad_faces(Eigen::MatrixXi& F, bool dedupe) {
  std::vector<std::array<int, 3>> kept;
  kept.reserve(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (a != b && b != c && a != c) kept.push_back({a, b, c});
  }
  if (dedupe) {
    std::map<std::array<int, 3>, std::vector<int>> by_set;
    for (size_t f = 0; f < kept.size(); ++f) by_set[sorted_face(kept[f][0], kept[f][1], kept[f][2])].push_back(f);
    std::vector<char> drop(kept.size(), 0);
    for (auto& [key, list] : by_set) {
      if (list.size() < 2) continue;
      // Orientation parity relative to the sorted order.
      auto parity = [&](int f) {
        const auto& t = kept[f];
        int inv = (t[0] > t[1]) + (t[0] > t[2]) + (t[1] > t[2]);
        return inv % 2;
      };
      int plus = 0, minus = 0;
      for (int f : list) (parity(f) ? minus : plus)++;
      // Keep |plus - minus| faces of the majority orientation.
      int keep = std::abs(plus - minus);
      const int keep_parity = plus >= minus ? 0 : 1;
      for (int f : list) {
        if (keep > 0 && parity(f) == keep_parity) {
          --keep;
        } else {
          drop[f] = 1;
        }
      }
    }
    std::vector<std::array<int, 3>> out;
    for (size_t f = 0; f < kept.size(); ++f)
      if (!drop[f]) out.push_back(kept[f]);
    kept.swap(out);
  }
  const int dropped = static_cast<int>(F.rows() - kept.size());
  F = to_matrix(kept);
  return dropped;
}

// ---------------------------------------------------------------------------------------------
// Hole filling (no new vertices)

// Welds boundary vertices at exactly the same position (split seams) onto the smallest index.
// Returns the number of vertices welded away.
int weld_boundary_seams(const Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  std::vector<int> bverts;
  for (const FaceEdge& e : face_edges(F))
    if (e.faces == 1) {
      bverts.push_back(e.a);
      bverts.push_back(e.b);
    }
  std::sort(bverts.begin(), bverts.end());
  bverts.erase(std::unique(bverts.begin(), bverts.end()), bverts.end());
  std::map<std::array<double, 3>, int> first;
  std::map<int, int> remap;
  for (int v : bverts) {
    auto [it, inserted] = first.emplace(std::array<double, 3>{V(v, 0), V(v, 1), V(v, 2)}, v);
    if (!inserted) remap[v] = it->second;
  }
  if (remap.empty()) return 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int j = 0; j < 3; ++j) {
      auto it = remap.find(F(f, j));
      if (it != remap.end()) F(f, j) = it->second;
    }
  return static_cast<int>(remap.size());
}

// Triangulates polygon P (vertex indices, in the orientation the new faces must have) with
// minimum total area (dynamic programming, Liepa 2003 without the dihedral term).
void triangulate_polygon(const Eigen::MatrixXd& V, const std::vector<int>& P, std::vector<std::array<int, 3>>& out) {
  const int L = static_cast<int>(P.size());
  if (L < 3) return;
  if (L > 400) {  // too long for O(L^3): fan
    for (int i = 1; i + 1 < L; ++i) out.push_back({P[0], P[i], P[i + 1]});
    return;
  }
  auto area = [&](int i, int m, int j) {
    const Eigen::Vector3d a = V.row(P[i]), b = V.row(P[m]), c = V.row(P[j]);
    return 0.5 * (b - a).cross(c - a).norm();
  };
  std::vector<double> cost(L * L, 0.0);
  std::vector<int> split(L * L, -1);
  for (int len = 2; len < L; ++len)
    for (int i = 0; i + len < L; ++i) {
      const int j = i + len;
      double best = INFINITY;
      int arg = i + 1;
      for (int m = i + 1; m < j; ++m) {
        const double c = cost[i * L + m] + cost[m * L + j] + area(i, m, j);
        if (c < best) {
          best = c;
          arg = m;
        }
      }
      cost[i * L + j] = best;
      split[i * L + j] = arg;
    }
  std::vector<std::pair<int, int>> stack{{0, L - 1}};
  while (!stack.empty()) {
    auto [i, j] = stack.back();
    stack.pop_back();
    if (j - i < 2) continue;
    const int m = split[i * L + j];
    out.push_back({P[i], P[m], P[j]});
    stack.emplace_back(i, m);
    stack.emplace_back(m, j);
  }
}

// Closes every boundary loop with new faces on its own vertices. Returns the number of loops.
int fill_holes(const Eigen::MatrixXd& V, Eigen::MatrixXi& F, int& added) {
  const std::vector<FaceEdge> edges = face_edges(F);
  std::multimap<int, int> next;  // boundary half-edges a -> b
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int j = 0; j < 3; ++j) {
      const int a = F(f, j), b = F(f, (j + 1) % 3);
      if (faces_using_edge(edges, a, b) == 1) next.emplace(a, b);
    }
  std::vector<std::array<int, 3>> faces;
  int loops = 0;
  while (!next.empty()) {
    std::vector<int> loop;
    auto it = next.begin();
    const int start = it->first;
    int cur = start;
    bool closed = false;
    while (true) {
      auto h = next.find(cur);
      if (h == next.end()) break;
      loop.push_back(cur);
      cur = h->second;
      next.erase(h);
      if (cur == start) {
        closed = true;
        break;
      }
    }
    if (!closed || loop.size() < 3) continue;
    ++loops;
    // Boundary half-edges run loop[i] -> loop[i+1]; new faces need the reverse direction.
    std::reverse(loop.begin(), loop.end());
    triangulate_polygon(V, loop, faces);
  }
  added = static_cast<int>(faces.size());
  if (!faces.empty()) {
    Eigen::MatrixXi G(F.rows() + faces.size(), 3);
    G.topRows(F.rows()) = F;
    for (size_t f = 0; f < faces.size(); ++f)
      for (int j = 0; j < 3; ++j) G(F.rows() + f, j) = faces[f][j];
    F.swap(G);
  }
  return loops;
}

// ---------------------------------------------------------------------------------------------
// Self-intersection repair by local smoothing

struct Adjacency {
  std::vector<std::vector<int>> neighbours;      // vertex -> vertices
  std::vector<std::vector<int>> incident_faces;  // vertex -> faces
};

Adjacency adjacency(int n, const Eigen::MatrixXi& F) {
  Adjacency A;
  A.neighbours.resize(n);
  A.incident_faces.resize(n);
  for (int f = 0; f < static_cast<int>(F.rows()); ++f)
    for (int j = 0; j < 3; ++j) {
      const int a = F(f, j), b = F(f, (j + 1) % 3);
      A.neighbours[a].push_back(b);
      A.neighbours[b].push_back(a);
      A.incident_faces[a].push_back(f);
    }
  for (auto& l : A.neighbours) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  return A;
}

std::vector<int> defect_vertices(const Eigen::MatrixXi& F, const SoupDefects& d) {
  std::vector<int> v;
  auto add = [&](int f) {
    for (int j = 0; j < 3; ++j) v.push_back(F(f, j));
  };
  for (auto [f, g] : d.intersecting_pairs) {
    add(f);
    add(g);
  }
  for (int f : d.degenerate_faces) add(f);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

struct RepairStats {
  int rounds = 0;    // smoothing rounds over all phases
  int max_ring = 0;  // largest ring of the defect vertices that was smoothed
  std::string phase; // the phase that cleaned the surface
};

// The k-ring of `seeds` (breadth-first search); `mark`/`stamp` avoid clearing per call.
std::vector<int> k_ring(const Adjacency& A, std::vector<int> seeds, int ring, std::vector<int>& mark, int stamp) {
  for (int v : seeds) mark[v] = stamp;
  size_t begin = 0;
  for (int k = 0; k < ring; ++k) {
    const size_t end = seeds.size();
    for (size_t i = begin; i < end; ++i)
      for (int u : A.neighbours[seeds[i]])
        if (mark[u] != stamp) {
          mark[u] = stamp;
          seeds.push_back(u);
        }
    begin = end;
  }
  return seeds;
}

// Umbrella (uniform Laplacian) vectors of the region; with `tangential`, their components along
// a normal estimated from the faces around the vertex's 1-ring are removed, which untangles a
// fold-over without shrinking thin parts.
Eigen::MatrixXd umbrella(const Eigen::MatrixXd& W, const Eigen::MatrixXi& F, const Adjacency& A,
                         const std::vector<int>& region, bool tangential) {
  Eigen::MatrixXd D(region.size(), 3);
  for (size_t i = 0; i < region.size(); ++i) {
    const int v = region[i];
    Eigen::RowVector3d avg = Eigen::RowVector3d::Zero();
    for (int u : A.neighbours[v]) avg += W.row(u);
    if (A.neighbours[v].empty()) {
      D.row(i).setZero();
      continue;
    }
    avg /= static_cast<double>(A.neighbours[v].size());
    Eigen::RowVector3d d = avg - W.row(v);
    if (tangential) {
      Eigen::Vector3d nrm = Eigen::Vector3d::Zero();
      auto add_faces = [&](int u) {
        for (int f : A.incident_faces[u]) {
          const Eigen::Vector3d a = W.row(F(f, 0)), b = W.row(F(f, 1)), c = W.row(F(f, 2));
          nrm += (b - a).cross(c - a);
        }
      };
      add_faces(v);
      for (int u : A.neighbours[v]) add_faces(u);
      const double len = nrm.norm();
      if (len > 0) {
        nrm /= len;
        d -= d.dot(nrm.transpose()) * nrm.transpose();
      }
    }
    D.row(i) = d;
  }
  return D;
}

// One phase of the repair: rounds of smoothing of the k-ring of the current defect vertices
// (k growing slowly). Each round tries steps of 1/16 .. 1/2 of the umbrella vector and stops at
// the first that leaves no defect, so vertices move as little as the schedule allows; when none
// does, `strong_steps` steps of 1/2 are kept and the next round starts from the defects left.
bool smoothing_phase(Eigen::MatrixXd& W, const Eigen::MatrixXi& F, const Adjacency& A, SoupDefects& defects,
                     bool tangential, int rounds, int rounds_per_ring, int strong_steps, RepairStats& stats,
                     std::vector<int>& mark,
                     int& stamp, bool verbose) {
  static constexpr double kSteps[] = {1.0 / 16, 1.0 / 8, 1.0 / 4, 1.0 / 2};
  for (int round = 0; round < rounds; ++round) {
    if (defects.clean()) return true;
    const int ring = round / rounds_per_ring;
    ++stats.rounds;
    stats.max_ring = std::max(stats.max_ring, ring);
    const std::vector<int> region = k_ring(A, defect_vertices(F, defects), ring, mark, ++stamp);
    const Eigen::MatrixXd D = umbrella(W, F, A, region, tangential);
    Eigen::MatrixXd base(region.size(), 3);
    for (size_t i = 0; i < region.size(); ++i) base.row(i) = W.row(region[i]);
    // Faces whose position changes: those around the region (and their defects).
    std::vector<char> active(F.rows(), 0);
    for (int v : region)
      for (int f : A.incident_faces[v]) active[f] = 1;
    bool clean = false;
    for (double t : kSteps) {
      for (size_t i = 0; i < region.size(); ++i) W.row(region[i]) = base.row(i) + t * D.row(i);
      defects = find_soup_defects(W, F, active);
      if ((clean = defects.clean())) break;
    }
    if (!clean) {
      // No small step is enough: take `strong_steps` steps of 1/2 (the 1/2 step is in place).
      for (int it = 1; it < strong_steps; ++it) {
        const Eigen::MatrixXd Dk = umbrella(W, F, A, region, tangential);
        for (size_t i = 0; i < region.size(); ++i) W.row(region[i]) += 0.5 * Dk.row(i);
      }
      if (strong_steps > 1) defects = find_soup_defects(W, F, active);
    }
    if (verbose)
      std::cerr << "tetrahedralize: repair round " << stats.rounds << (tangential ? " (tangential" : " (full")
                << ", ring " << ring << ", " << region.size() << " vertices): " << defects.intersecting_pairs.size()
                << " intersecting pairs, " << defects.degenerate_faces.size() << " degenerate faces left\n";
  }
  return defects.clean();
}

// Removes intersecting and degenerate faces by moving vertices near them: first tangential
// smoothing (keeps the shape, no shrinking of thin parts), then, from the original positions
// again, full umbrella smoothing over growing rings. Returns true when the soup is clean.
bool smooth_until_clean(Eigen::MatrixXd& W, const Eigen::MatrixXi& F, const Adjacency& A, SoupDefects defects,
                        RepairStats& stats, bool verbose) {
  if (defects.clean()) return true;
  std::vector<int> mark(W.rows(), -1);
  int stamp = 0;
  const Eigen::MatrixXd W0 = W;
  const SoupDefects d0 = defects;
  if (smoothing_phase(W, F, A, defects, /*tangential=*/true, 24, 4, 1, stats, mark, stamp, verbose)) {
    stats.phase = "tangential";
    return true;
  }
  W = W0;
  defects = d0;
  if (smoothing_phase(W, F, A, defects, /*tangential=*/false, 60, 3, 3, stats, mark, stamp, verbose)) {
    stats.phase = "full";
    return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// TetGen

using detail::run_tetgen;
using detail::TetgenMesh;

double signed_tet_volume(const Eigen::MatrixXd& V, int a, int b, int c, int d) {
  const Eigen::Vector3d pa = V.row(a), pb = V.row(b), pc = V.row(c), pd = V.row(d);
  return (pb - pa).dot((pc - pa).cross(pd - pa)) / 6.0;
}

// A tet whose volume is below 1e-12 of its longest edge cubed: co-planar or co-circular vertices,
// to which exact predicates give a tiny volume and double arithmetic none or the wrong sign.
bool is_flat_tet(const Eigen::MatrixXd& V, int a, int b, int c, int d) {
  const int v[4] = {a, b, c, d};
  double longest = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) longest = std::max(longest, (V.row(v[i]) - V.row(v[j])).norm());
  return !(std::abs(signed_tet_volume(V, a, b, c, d)) > 1e-12 * longest * longest * longest);
}

// Drops flat tets (is_flat_tet) and returns how many. TetGen -Y leaves one where four boundary
// vertices are co-planar and the boundary triangulation forbids the flip that would remove it
// (3 of the 506 benchmark shapes simplified to 3,000 vertices); it holds no volume, so dropping
// it changes neither Eq. 4 nor Eq. 5, while keeping it makes the rest state degenerate.
int drop_flat_tets(const Eigen::MatrixXd& V, Eigen::MatrixXi& T) {
  Eigen::Index kept = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    if (!is_flat_tet(V, T(t, 0), T(t, 1), T(t, 2), T(t, 3))) T.row(kept++) = T.row(t);
  const int dropped = static_cast<int>(T.rows() - kept);
  T.conservativeResize(kept, 4);
  return dropped;
}

// Orients every tet positively (flat tets, whose sign means nothing, dropped before).
void orient_tets(const Eigen::MatrixXd& V, Eigen::MatrixXi& T) {
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    if (signed_tet_volume(V, T(t, 0), T(t, 1), T(t, 2), T(t, 3)) < 0) std::swap(T(t, 2), T(t, 3));
}

std::vector<std::array<int, 3>> boundary_faces(const Eigen::MatrixXi& T) {
  std::vector<std::array<int, 3>> all;
  all.reserve(4 * T.rows());
  static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (const auto& f : kFace) all.push_back(sorted_face(T(t, f[0]), T(t, f[1]), T(t, f[2])));
  std::sort(all.begin(), all.end());
  std::vector<std::array<int, 3>> out;
  for (size_t i = 0; i < all.size();) {
    size_t j = i;
    while (j < all.size() && all[j] == all[i]) ++j;
    if (j - i == 1) out.push_back(all[i]);
    i = j;
  }
  return out;
}

// Turns TetGen's output into the result: maps point k < ids.size() to input vertex ids[k] and
// Steiner points to n, n+1, ...; orients tets; checks volumes and the boundary.
bool assemble(const Eigen::MatrixXd& W, const Eigen::MatrixXi& F, const std::vector<int>& ids, const TetgenMesh& tg,
              TetrahedralizeResult& res, std::string& why) {
  const int n = static_cast<int>(W.rows());
  const int given = static_cast<int>(ids.size());
  if (tg.V.rows() < given) {
    why = "TetGen dropped input points";
    return false;
  }
  for (int k = 0; k < given; ++k)
    if (tg.V.row(k) != W.row(ids[k])) {
      why = "TetGen renumbered the input points";
      return false;
    }
  const int steiner = static_cast<int>(tg.V.rows()) - given;
  res.V.resize(n + steiner, 3);
  res.V.topRows(n) = W;
  if (steiner > 0) res.V.bottomRows(steiner) = tg.V.bottomRows(steiner);
  res.T.resize(tg.T.rows(), 4);
  for (Eigen::Index t = 0; t < tg.T.rows(); ++t)
    for (int j = 0; j < 4; ++j) {
      const int k = tg.T(t, j);
      if (k < 0 || k >= tg.V.rows()) {
        why = "TetGen returned an invalid tet";
        return false;
      }
      res.T(t, j) = k < given ? ids[k] : n + (k - given);
    }
  res.dropped_flat_tets = drop_flat_tets(res.V, res.T);
  if (res.T.rows() == 0) {
    why = "every tet TetGen returned is flat";
    return false;
  }
  orient_tets(res.V, res.T);
  const auto bnd = boundary_faces(res.T);
  for (const auto& f : bnd)
    if (f[2] >= n) {
      why = "Steiner point on the boundary";
      return false;
    }
  std::vector<std::array<int, 3>> input;
  input.reserve(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) input.push_back(sorted_face(F(f, 0), F(f, 1), F(f, 2)));
  std::sort(input.begin(), input.end());
  input.erase(std::unique(input.begin(), input.end()), input.end());
  res.boundary_matches_input = bnd == input;  // both sorted
  const std::vector<char> used = used_vertices(n, res.T);  // Steiner points (>= n) skipped
  res.isolated_vertices.clear();
  for (int i = 0; i < n; ++i)
    if (!used[i]) res.isolated_vertices.push_back(i);
  return true;
}

std::string number(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

// ---------------------------------------------------------------------------------------------

struct Problem {
  explicit Problem(const TetrahedralizeOptions& o) : options(o) {}
  const TetrahedralizeOptions& options;
  int n = 0;
  double enclosed_volume = 0.0;  // |divergence-theorem volume| of the input surface
  double orientation = 1.0;      // -1 when the surface is oriented inwards
  std::string switches;          // TetGen switches for the PLC paths

  void log(const std::string& s) const {
    if (options.verbose) std::cerr << "tetrahedralize: " << s << "\n";
  }
};

double divergence_volume(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  double vol = 0.0;
  const Eigen::RowVector3d c = V.colwise().mean();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)) - c, b = V.row(F(f, 1)) - c, d = V.row(F(f, 2)) - c;
    vol += a.dot(b.cross(d)) / 6.0;
  }
  return vol;
}

// Points given to TetGen: every vertex used by a face, plus unused vertices strictly inside the
// surface that do not coincide with another vertex.
std::vector<int> tetgen_points(const Problem& pb, const Eigen::MatrixXd& W, const Eigen::MatrixXi& F) {
  std::vector<char> used = used_vertices(pb.n, F);
  std::vector<int> loose;
  for (int i = 0; i < pb.n; ++i)
    if (!used[i]) loose.push_back(i);
  if (!loose.empty()) {
    std::map<std::array<double, 3>, int> pos;
    for (int i = 0; i < pb.n; ++i)
      if (used[i]) pos.emplace(std::array<double, 3>{W(i, 0), W(i, 1), W(i, 2)}, i);
    WindingNumber wn(W, F);
    int inside = 0;
    for (int i : loose) {
      const std::array<double, 3> key{W(i, 0), W(i, 1), W(i, 2)};
      if (pos.count(key)) continue;
      if (pb.orientation * wn(W.row(i).transpose()) > 0.5) {
        used[i] = 1;
        pos.emplace(key, i);
        ++inside;
      }
    }
    pb.log(std::to_string(loose.size()) + " vertices used by no face, " + std::to_string(inside) +
           " of them inside the surface kept as interior points");
  }
  std::vector<int> ids;
  for (int i = 0; i < pb.n; ++i)
    if (used[i]) ids.push_back(i);
  return ids;
}

// TetGen on the PLC (W, F). Returns an empty string on success.
std::string try_plc(const Problem& pb, const Eigen::MatrixXd& W, const Eigen::MatrixXi& F,
                    TetrahedralizeResult& res) {
  const std::vector<int> ids = tetgen_points(pb, W, F);
  std::vector<int> local(pb.n, -1);
  for (size_t k = 0; k < ids.size(); ++k) local[ids[k]] = static_cast<int>(k);
  Eigen::MatrixXd P(ids.size(), 3);
  for (size_t k = 0; k < ids.size(); ++k) P.row(k) = W.row(ids[k]);
  Eigen::MatrixXi G(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int j = 0; j < 3; ++j) G(f, j) = local[F(f, j)];
  TetgenMesh tg;
  std::string why = run_tetgen(P, &G, pb.switches, pb.options.verbose, tg);
  if (!why.empty()) return why;
  if (!assemble(W, F, ids, tg, res, why)) return why;
  return {};
}

// Last resort: Delaunay tetrahedralization of the vertices, tets kept by winding number.
std::string try_delaunay_winding(const Problem& pb, const Eigen::MatrixXd& W, const Eigen::MatrixXi& F,
                                 TetrahedralizeResult& res) {
  // Unique positions only: TetGen would skip duplicates anyway.
  std::map<std::array<double, 3>, int> pos;
  std::vector<int> ids;
  const std::vector<char> used = used_vertices(pb.n, F);
  WindingNumber wn(W, F);
  for (int i = 0; i < pb.n; ++i) {
    if (!used[i] && pb.orientation * wn(W.row(i).transpose()) <= 0.5) continue;  // loose and outside
    if (pos.emplace(std::array<double, 3>{W(i, 0), W(i, 1), W(i, 2)}, i).second) ids.push_back(i);
  }
  Eigen::MatrixXd P(ids.size(), 3);
  for (size_t k = 0; k < ids.size(); ++k) P.row(k) = W.row(ids[k]);
  TetgenMesh tg;
  std::string why = run_tetgen(P, nullptr, pb.options.verbose ? "J" : "JQ", pb.options.verbose, tg);
  if (!why.empty()) return why;
  if (tg.V.rows() != P.rows()) return "Delaunay added points";
  Eigen::MatrixXd C(tg.T.rows(), 3);
  for (Eigen::Index t = 0; t < tg.T.rows(); ++t)
    C.row(t) = 0.25 * (tg.V.row(tg.T(t, 0)) + tg.V.row(tg.T(t, 1)) + tg.V.row(tg.T(t, 2)) + tg.V.row(tg.T(t, 3)));
  const Eigen::VectorXd w = pb.orientation * wn.evaluate(C);
  std::vector<char> keep(tg.T.rows(), 0);
  std::vector<int> best(P.rows(), -1);  // per point: incident tet of largest winding number
  std::vector<char> covered(P.rows(), 0);
  // Flat tets are never kept.
  for (Eigen::Index t = 0; t < tg.T.rows(); ++t) {
    if (is_flat_tet(tg.V, tg.T(t, 0), tg.T(t, 1), tg.T(t, 2), tg.T(t, 3))) continue;
    keep[t] = w(t) > 0.5;
    for (int j = 0; j < 4; ++j) {
      const int k = tg.T(t, j);
      if (keep[t]) covered[k] = 1;
      if (best[k] < 0 || w(t) > w(best[k])) best[k] = static_cast<int>(t);
    }
  }
  int added = 0;
  for (Eigen::Index k = 0; k < P.rows(); ++k)
    if (!covered[k] && best[k] >= 0 && !keep[best[k]]) {
      keep[best[k]] = 1;
      ++added;
    }
  TetgenMesh kept;
  kept.V = tg.V;
  kept.T.resize(std::count(keep.begin(), keep.end(), 1), 4);
  for (Eigen::Index t = 0, r = 0; t < tg.T.rows(); ++t)
    if (keep[t]) kept.T.row(r++) = tg.T.row(t);
  pb.log("delaunay-winding: kept " + std::to_string(kept.T.rows()) + " of " + std::to_string(tg.T.rows()) +
         " Delaunay tets (" + std::to_string(added) + " added to cover vertices)");
  if (!assemble(W, F, ids, kept, res, why)) return why;
  return {};
}


// Returns the bounding-box diagonal it measured (stably: a tiny box must not read as 0).
double check_input(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const TetrahedralizeOptions& options) {
  if (V.cols() != 3 || V.rows() < 4) throw Error("tetrahedralize: need at least 4 vertices with 3 coordinates");
  // Three triangles can be an open surface the repair closes (a tet with a face missing); the
  // count of proper triangles (three distinct corners, non-zero area) is checked below, as the
  // repair drops the others.
  if (F.cols() != 3 || F.rows() < 3) throw Error("tetrahedralize: need at least 3 triangles");
  if (!V.allFinite()) throw Error("tetrahedralize: vertex coordinates are not finite");
  const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).stableNorm();
  if (!extent_is_supported(diagonal))
    throw Error("tetrahedralize: " + unsupported_extent_message(diagonal));
  if (F.minCoeff() < 0 || F.maxCoeff() >= V.rows())
    throw Error("tetrahedralize: face index out of range (" + std::to_string(V.rows()) + " vertices)");
  if (options.quality < 0) throw Error("tetrahedralize: quality bound must be >= 0");
  if (options.quality > 0 && options.quality < 1)
    throw Error("tetrahedralize: a quality bound must be 0 (none) or at least 1 (TetGen does not finish below that)");
  // Vertices in one plane (or on one line) enclose nothing, and TetGen aborts on them (an
  // assertion in its predicates, or a segmentation fault) instead of failing.
  // Only proper triangles count (no repeated corner, not zero-area as `unfold check` counts them):
  // the repair drops faces that repeat a corner or have no area, and
  // one triangle plus such faces reached TetGen, which aborted on the flat remainder.
  Eigen::MatrixXi proper(F.rows(), 3);
  Eigen::Index proper_count = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (a == b || b == c || a == c) continue;
    if (io::is_zero_area_triangle(V.row(a).transpose(), V.row(b).transpose(), V.row(c).transpose(), diagonal))
      continue;
    proper.row(proper_count++) = F.row(f);
  }
  if (proper_count < 3)
    throw Error(fmt::format("tetrahedralize: {} of the {} triangles have three distinct corners and an area: "
                            "at least 3 are needed to enclose a volume",
                            proper_count, F.rows()));
  proper.conservativeResize(proper_count, 3);
  std::vector<char> used = used_vertices(static_cast<int>(V.rows()), proper);
  // Fewer than 4 distinct corners cannot span a volume (and would leave the SVD fewer than 3 values).
  if (std::count(used.begin(), used.end(), 1) < 4)
    throw Error("tetrahedralize: the faces use fewer than 4 vertices: they enclose no volume");
  Eigen::MatrixXd P(std::count(used.begin(), used.end(), 1), 3);
  for (Eigen::Index i = 0, k = 0; i < V.rows(); ++i)
    if (used[i]) P.row(k++) = V.row(i);
  const Eigen::MatrixXd C = P.rowwise() - P.colwise().mean();
  const Eigen::Vector3d spread = Eigen::JacobiSVD<Eigen::MatrixXd>(C).singularValues();
  if (!(spread[2] > 1e-9 * spread[0]))
    throw Error(spread[1] > 1e-9 * spread[0] ? "tetrahedralize: the surface is flat (all its vertices lie in one plane): it encloses no volume"
                                             : "tetrahedralize: the surface's vertices lie on one line or at one point: it encloses no volume");
  if (options.max_volume_fraction < 0) throw Error("tetrahedralize: max volume fraction must be >= 0");
  return diagonal;
}

// For each isolated vertex, a vertex some tet uses at exactly the same input position, or -1.
std::vector<int> isolated_stand_ins(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T, const std::vector<int>& isolated) {
  std::vector<int> out(isolated.size(), -1);
  if (isolated.empty()) return out;
  const std::vector<char> used = used_vertices(static_cast<int>(V.rows()), T);  // Steiner points skipped
  std::map<std::array<double, 3>, int> position;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (used[i]) position.emplace(std::array<double, 3>{V(i, 0), V(i, 1), V(i, 2)}, static_cast<int>(i));
  for (size_t k = 0; k < isolated.size(); ++k) {
    const int v = isolated[k];
    const auto it = position.find({V(v, 0), V(v, 1), V(v, 2)});
    if (it != position.end()) out[k] = it->second;
  }
  return out;
}

// Fills the displacement fields of the result from the original and the final positions.
void record_displacement(const Eigen::MatrixXd& V, const Eigen::MatrixXd& W, TetrahedralizeResult& res) {
  res.max_repair_displacement = 0.0;
  res.repaired_vertices = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const double d = (W.row(i) - V.row(i)).norm();
    if (d > 0) {
      ++res.repaired_vertices;
      res.max_repair_displacement = std::max(res.max_repair_displacement, d);
    }
  }
}

}  // namespace

TetrahedralizeResult tetrahedralize_by_winding_number(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                      const TetrahedralizeOptions& options) {
  const double diagonal = check_input(V, F, options);
  TetrahedralizeResult res;
  Problem pb(options);
  pb.n = static_cast<int>(V.rows());
  res.bbox_diagonal = diagonal;
  Eigen::MatrixXi G = F;
  res.removed_faces = drop_bad_faces(G, /*dedupe=*/false);
  const double vol = divergence_volume(V, G);
  pb.orientation = vol < 0 ? -1.0 : 1.0;
  pb.enclosed_volume = std::abs(vol);
  const std::string why = try_delaunay_winding(pb, V, G, res);
  if (!why.empty()) throw Error("tetrahedralize: delaunay-winding failed: " + why);
  res.path = "delaunay-winding";
  res.attempts.push_back("delaunay-winding: ok");
  res.isolated_stand_ins = isolated_stand_ins(V, res.T, res.isolated_vertices);
  return res;
}

TetrahedralizeResult tetrahedralize(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                    const TetrahedralizeOptions& options) {
  const auto t0 = Clock::now();
  const double diagonal = check_input(V, F, options);

  TetrahedralizeResult res;
  Problem pb(options);
  pb.n = static_cast<int>(V.rows());
  res.bbox_diagonal = diagonal;

  Eigen::MatrixXd W = V;
  Eigen::MatrixXi G = F;
  res.removed_faces = drop_bad_faces(G, /*dedupe=*/false);
  if (res.removed_faces > 0) pb.log(std::to_string(res.removed_faces) + " faces repeating a vertex index dropped");

  const EdgeStats es = edge_stats(G);
  if (es.boundary > 0 || es.nonmanifold > 0) {
    std::ostringstream what;
    if (es.boundary > 0) what << "open surface: " << es.boundary << " boundary edges";
    if (es.nonmanifold > 0)
      what << (es.boundary > 0 ? ", " : "") << "non-manifold surface: " << es.nonmanifold
           << " edges shared by more than two faces";
    if (!options.repair) throw Error(what.str() + "; rerun without --no-repair to close or fill it");
    pb.log(what.str());
  }
  const double vol = divergence_volume(W, G);
  pb.orientation = vol < 0 ? -1.0 : 1.0;
  pb.enclosed_volume = std::abs(vol);
  pb.switches = "pYJ";
  if (!options.verbose) pb.switches += "Q";
  if (options.quality > 0) pb.switches += "q" + number(options.quality);
  if (options.max_volume_fraction > 0 && pb.enclosed_volume > 0)
    pb.switches += "a" + number(options.max_volume_fraction * pb.enclosed_volume);

  auto finish = [&](const std::string& path) {
    res.path = path;
    res.isolated_stand_ins = isolated_stand_ins(V, res.T, res.isolated_vertices);
    res.attempts.push_back(path + ": ok");
    record_displacement(V, W, res);
    pb.log(path + ": " + std::to_string(res.T.rows()) + " tets, " + std::to_string(res.V.rows() - pb.n) +
           " interior Steiner points, " + std::to_string(res.isolated_vertices.size()) + " isolated vertices, " +
           std::to_string(res.repaired_vertices) + " vertices moved (max " + number(res.max_repair_displacement) +
           " = " + number(res.max_repair_displacement / res.bbox_diagonal) + " bbox diagonal), " +
           number(seconds_since(t0)) + " s");
    return res;
  };
  auto failed = [&](const std::string& path, const std::string& why) {
    res.attempts.push_back(path + ": failed (" + why + ")");
    pb.log(res.attempts.back());
  };

  // (1) plain TetGen when the surface is clean and closed.
  SoupDefects defects = find_soup_defects(W, G);
  res.intersecting_pairs = static_cast<int>(defects.intersecting_pairs.size());
  res.degenerate_faces = static_cast<int>(defects.degenerate_faces.size());
  pb.log(std::to_string(res.intersecting_pairs) + " intersecting face pairs, " + std::to_string(res.degenerate_faces) +
         " degenerate faces (" + number(seconds_since(t0)) + " s)");
  const bool closed = es.boundary == 0;
  if (defects.clean() && closed) {
    const std::string why = try_plc(pb, W, G, res);
    if (why.empty()) return finish("tetgen");
    failed("tetgen", why);
  } else if (!options.repair) {
    std::ostringstream what;
    what << "self-intersecting surface: " << res.intersecting_pairs << " intersecting face pairs, "
         << res.degenerate_faces << " degenerate faces; rerun without --no-repair to repair it";
    throw Error(what.str());
  } else {
    failed("tetgen", closed ? "surface self-intersects" : "surface is open");
  }
  if (!options.repair) throw Error("tetrahedralize failed: " + res.attempts.back() + "; rerun without --no-repair to repair it");

  // (2) close holes, remove intersections by local smoothing, then TetGen.
  {
    const int dropped = drop_bad_faces(G, /*dedupe=*/true);
    res.removed_faces += dropped;
    bool faces_changed = dropped > 0;
    if (es.boundary > 0) {
      const int welded = weld_boundary_seams(W, G);
      if (welded > 0) {
        res.removed_faces += drop_bad_faces(G, true);
        pb.log(std::to_string(welded) + " coincident boundary vertices welded");
      }
      res.filled_holes = fill_holes(W, G, res.added_faces);
      faces_changed = true;
      pb.log(std::to_string(res.filled_holes) + " holes closed with " + std::to_string(res.added_faces) + " faces");
    }
    const Adjacency A = adjacency(pb.n, G);
    if (faces_changed) defects = find_soup_defects(W, G);
    RepairStats stats;
    const bool clean = smooth_until_clean(W, G, A, defects, stats, options.verbose);
    pb.log("repair: " + std::to_string(stats.rounds) + " rounds, ring up to " + std::to_string(stats.max_ring) +
           (clean ? ", " + stats.phase + " smoothing" : "") +
           (clean ? ", clean" : ", NOT clean") + " (" + number(seconds_since(t0)) + " s)");
    if (clean) {
      const std::string why = try_plc(pb, W, G, res);
      if (why.empty()) return finish("tetgen-after-repair");
      failed("tetgen-after-repair", why);
    } else {
      failed("tetgen-after-repair", "intersections remain after smoothing");
    }
  }

  // (3) last resort on the original positions.
  W = V;
  {
    const std::string why = try_delaunay_winding(pb, W, G, res);
    if (why.empty()) return finish("delaunay-winding");
    failed("delaunay-winding", why);
  }
  std::string all;
  for (const auto& a : res.attempts) all += (all.empty() ? "" : "; ") + a;
  throw Error("tetrahedralize failed: " + all);
}

}  // namespace unfold::tet
