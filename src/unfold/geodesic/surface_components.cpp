#include "unfold/geodesic/surface_components.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>

#include "unfold/common/error.hpp"
#include "unfold/common/union_find.hpp"

namespace unfold::geodesic {

void check_triangle_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  if (V.rows() > 0 && V.cols() != 3) throw Error(fmt::format("vertex matrix has {} columns, expected 3", V.cols()));
  if (F.rows() > 0 && F.cols() != 3) throw Error(fmt::format("face matrix has {} columns, expected 3", F.cols()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= V.rows())
        throw Error(fmt::format("face {} refers to vertex {}, but the mesh has {} vertices", f, F(f, k), V.rows()));
}

SurfaceComponents surface_components(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  check_triangle_mesh(V, F);
  const int n = static_cast<int>(V.rows());
  SurfaceComponents c;
  c.referenced.assign(n, 0);
  c.usable_face.assign(F.rows(), 0);
  UnionFind sets(n);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), d = F(f, 2);
    if (a == b || b == d || a == d) continue;
    const Eigen::Vector3d p = V.row(a), q = V.row(b), r = V.row(d);
    const double twice_area = (q - p).cross(r - p).norm();
    const double longest2 = std::max({(q - p).squaredNorm(), (r - q).squaredNorm(), (p - r).squaredNorm()});
    if (!(twice_area > 1e-12 * longest2)) continue;  // also rejects NaN coordinates
    c.usable_face[f] = 1;
    c.referenced[a] = c.referenced[b] = c.referenced[d] = 1;
    sets.unite(a, b);
    sets.unite(a, d);
  }
  // Roots are the lowest index of their class (union keeps the smaller root), so labelling in
  // vertex order numbers components by their first vertex.
  c.label.assign(n, -1);
  for (int v = 0; v < n; ++v) {
    const int root = sets.find(v);
    if (root == v) {
      c.label[v] = c.count++;
      c.vertex_count.push_back(0);
      c.first_vertex.push_back(v);
    } else {
      c.label[v] = c.label[root];
    }
    ++c.vertex_count[c.label[v]];
  }
  for (int k = 0; k < c.count; ++k)
    if (c.referenced[c.first_vertex[k]] && (c.largest < 0 || c.vertex_count[k] > c.vertex_count[c.largest]))
      c.largest = k;
  return c;
}

}  // namespace unfold::geodesic
