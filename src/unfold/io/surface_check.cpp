#include "unfold/io/surface_check.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include "unfold/common/coordinate_range.hpp"
#include "unfold/common/error.hpp"
#include "unfold/common/union_find.hpp"

namespace unfold::io {
namespace {

struct HalfEdge {
  int lo, hi;        // vertex indices, lo < hi
  int corner_lo;     // corner (3 f + k) of the face at lo
  int corner_hi;     // corner of the face at hi
  bool forward;      // the face traverses lo -> hi
};

}  // namespace

bool SurfaceDefects::clean() const {
  return non_finite_vertices == 0 && out_of_range_faces == 0 && unreferenced_vertices == 0 &&
         duplicate_vertices == 0 && repeated_index_faces == 0 && zero_area_faces == 0 && duplicate_faces == 0 &&
         boundary_edges == 0 && non_manifold_edges == 0 && non_manifold_vertices == 0 && misoriented_edges == 0 &&
         components == 1 && extent_is_supported(bbox_diagonal);
}

std::string SurfaceDefects::describe() const {
  std::vector<std::string> parts;
  auto add = [&](int count, const char* what) {
    if (count > 0) parts.push_back(fmt::format("{} {}", count, what));
  };
  if (faces == 0) parts.push_back("no faces");
  if (faces > 0 && bbox_diagonal == 0)
    parts.push_back("every vertex at the same point (bounding-box diagonal 0)");
  else if (faces > 0 && !extent_is_supported(bbox_diagonal))
    parts.push_back(fmt::format("bounding-box diagonal {:.3g}, outside the supported {:g} to {:g}", bbox_diagonal,
                                kMinSupportedExtent, kMaxSupportedExtent));
  add(non_finite_vertices, "vertices with non-finite coordinates");
  add(out_of_range_faces, "faces with out-of-range vertex indices");
  if (boundary_edges > 0) parts.push_back(fmt::format("open surface ({} boundary edges)", boundary_edges));
  add(non_manifold_edges, "non-manifold edges (more than two faces)");
  add(non_manifold_vertices, "non-manifold vertices");
  if (misoriented_edges > 0)
    parts.push_back(fmt::format("inconsistent orientation ({} edges traversed twice in one direction)", misoriented_edges));
  if (components > 1) parts.push_back(fmt::format("{} components", components));
  add(repeated_index_faces, "faces repeating a vertex");
  add(zero_area_faces, "zero-area faces");
  add(duplicate_faces, "duplicate faces");
  add(duplicate_vertices, "duplicate vertices");
  add(unreferenced_vertices, "vertices in no face");
  if (parts.empty()) return "no defects";
  std::string out = parts[0];
  for (size_t i = 1; i < parts.size(); ++i) out += ", " + parts[i];
  return out;
}

bool is_zero_area_triangle(const Eigen::Vector3d& pa, const Eigen::Vector3d& pb, const Eigen::Vector3d& pc,
                           double diagonal) {
  // Areas relative to the squared diagonal, computed on scaled edges: the products of a tiny
  // shape's edges underflow (a 1e-100 shape's areas would all read as 0). A diagonal of 0 (one
  // point) makes every triangle zero-area.
  const double inverse_diagonal = diagonal > 0 ? 1.0 / diagonal : 0.0;
  return 0.5 * ((pb - pa) * inverse_diagonal).cross((pc - pa) * inverse_diagonal).norm() <= 1e-12;
}

SurfaceDefects check_surface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  // The shapes are the caller's contract (the readers always give n x 3 and m x 3); bad content
  // is counted below, a wrong shape would read outside the matrices.
  if ((V.size() > 0 && V.cols() != 3) || (F.size() > 0 && F.cols() != 3))
    throw Error("check_surface: V must be n x 3 and F m x 3");
  SurfaceDefects d;
  const int n = static_cast<int>(V.rows());
  const int m = static_cast<int>(F.rows());
  d.vertices = n;
  d.faces = m;
  for (int i = 0; i < n; ++i) d.non_finite_vertices += !V.row(i).allFinite();

  // Faces that can be used at all, and the ones that are degenerate.
  std::vector<char> usable(m, 0);
  std::vector<char> referenced(n, 0);
  d.bbox_diagonal = finite_bounding_box_diagonal(V);
  for (int f = 0; f < m; ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (a < 0 || b < 0 || c < 0 || a >= n || b >= n || c >= n) {
      ++d.out_of_range_faces;
      continue;
    }
    referenced[a] = referenced[b] = referenced[c] = 1;
    if (a == b || b == c || a == c) {
      ++d.repeated_index_faces;
      continue;
    }
    usable[f] = 1;
    const Eigen::Vector3d pa = V.row(a).transpose(), pb = V.row(b).transpose(), pc = V.row(c).transpose();
    if (pa.allFinite() && pb.allFinite() && pc.allFinite() && is_zero_area_triangle(pa, pb, pc, d.bbox_diagonal))
      ++d.zero_area_faces;
  }
  for (int i = 0; i < n; ++i) d.unreferenced_vertices += !referenced[i];

  // Duplicate vertices: referenced ones at one position.
  std::vector<int> order;
  for (int i = 0; i < n; ++i)
    if (referenced[i] && V.row(i).allFinite()) order.push_back(i);
  auto position_less = [&V](int a, int b) {
    for (int c = 0; c < 3; ++c)
      if (V(a, c) != V(b, c)) return V(a, c) < V(b, c);
    return a < b;
  };
  std::sort(order.begin(), order.end(), position_less);
  for (size_t k = 1; k < order.size(); ++k) d.duplicate_vertices += V.row(order[k]) == V.row(order[k - 1]);

  // Duplicate faces (same vertex set).
  std::vector<std::array<int, 3>> sorted_faces;
  for (int f = 0; f < m; ++f)
    if (usable[f]) {
      std::array<int, 3> t{F(f, 0), F(f, 1), F(f, 2)};
      std::sort(t.begin(), t.end());
      sorted_faces.push_back(t);
    }
  std::sort(sorted_faces.begin(), sorted_faces.end());
  for (size_t k = 1; k < sorted_faces.size(); ++k) d.duplicate_faces += sorted_faces[k] == sorted_faces[k - 1];

  // Edges: boundary, non-manifold, orientation; corners joined across edges give the fans.
  std::vector<HalfEdge> edges;
  edges.reserve(static_cast<size_t>(3 * m));
  for (int f = 0; f < m; ++f) {
    if (!usable[f]) continue;
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      const int ca = 3 * f + k, cb = 3 * f + (k + 1) % 3;
      edges.push_back(a < b ? HalfEdge{a, b, ca, cb, true} : HalfEdge{b, a, cb, ca, false});
    }
  }
  std::sort(edges.begin(), edges.end(),
            [](const HalfEdge& x, const HalfEdge& y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
  UnionFind corners(3 * m);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const size_t count = j - i;
    if (count == 1) ++d.boundary_edges;
    if (count > 2) ++d.non_manifold_edges;
    if (count == 2 && edges[i].forward == edges[i + 1].forward) ++d.misoriented_edges;
    for (size_t k = i + 1; k < j; ++k) {
      corners.unite(edges[k].corner_lo, edges[i].corner_lo);
      corners.unite(edges[k].corner_hi, edges[i].corner_hi);
    }
    i = j;
  }
  // A vertex is non-manifold when its corners form more than one fan.
  std::vector<int> first_fan(n, -1);
  std::vector<char> counted(n, 0);
  for (int f = 0; f < m; ++f) {
    if (!usable[f]) continue;
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k), root = corners.find(3 * f + k);
      if (first_fan[v] < 0) {
        first_fan[v] = root;
      } else if (first_fan[v] != root && !counted[v]) {
        counted[v] = 1;
        ++d.non_manifold_vertices;
      }
    }
  }

  // Components of the faces (through shared vertices).
  UnionFind vertices(n);
  for (int f = 0; f < m; ++f)
    if (usable[f]) {
      vertices.unite(F(f, 0), F(f, 1));
      vertices.unite(F(f, 0), F(f, 2));
    }
  std::vector<char> is_root(n, 0);
  for (int f = 0; f < m; ++f)
    if (usable[f]) is_root[vertices.find(F(f, 0))] = 1;
  d.components = static_cast<int>(std::count(is_root.begin(), is_root.end(), 1));
  return d;
}

}  // namespace unfold::io
