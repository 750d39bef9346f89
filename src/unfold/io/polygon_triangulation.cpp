// Triangulation of the polygons (more than 3 corners) that OFF, OBJ, PLY and STL files may hold.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/utility.h>

#include <algorithm>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "unfold/io/io_detail.hpp"

namespace unfold::io::detail {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

// Appends the fan (0, 1, 2), (0, 2, 3), ... of the polygon corners[0..n) to tri.
void fan(const int* corners, std::size_t n, std::vector<int>& tri) {
  for (std::size_t i = 1; i + 1 < n; ++i) tri.insert(tri.end(), {corners[0], corners[i], corners[i + 1]});
}

}  // namespace

void triangulate_polygon(const std::vector<double>& xyz, const int* corners, std::size_t n, std::vector<int>& tri) {
  auto point = [&](std::size_t i) { return Eigen::Vector3d(xyz[3 * corners[i]], xyz[3 * corners[i] + 1], xyz[3 * corners[i] + 2]); };
  // Newell's normal: the polygon's area vector, defined for non-planar polygons too.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) normal += point(i).cross(point((i + 1) % n));
  // A polygon that turns the same way at every corner (seen along its normal) is convex: the fan
  // from its first corner is a valid triangulation, and the one files expect (a quad's 0-2 split).
  std::size_t reflex = n, reflex_corners = 0;
  std::vector<char> flat(n, 0);  // a corner on the segment between its neighbours
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d a = point((i + n - 1) % n), b = point(i), c = point((i + 1) % n);
    const Eigen::Vector3d turn = (b - a).cross(c - b);
    flat[i] = turn.norm() <= 1e-12 * (b - a).norm() * (c - b).norm() && (b - a).dot(c - b) > 0;
    if (!flat[i] && turn.dot(normal) < 0) {
      reflex = i;
      ++reflex_corners;
    }
  }
  const bool convex = reflex_corners == 0;
  const std::size_t flat_corners = std::count(flat.begin(), flat.end(), 1);
  // A polygon that visits a vertex twice is degenerate whatever its split (check reports it);
  // CGAL's search is not for such polygons and was slow on them.
  std::vector<int> sorted(corners, corners + n);
  std::sort(sorted.begin(), sorted.end());
  const bool repeats = std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
  if (repeats || !(normal.squaredNorm() > 0)) {
    fan(corners, n, tri);
    return;
  }
  if (convex && flat_corners == 0) {
    fan(corners, n, tri);
    return;
  }
  // A convex polygon with corners on its edges (a T-junction's extra vertex): the fan from a
  // corner next to such a flat corner would hold a zero-area triangle. A fan from a corner whose
  // two neighbours both turn has none; when every corner has a flat neighbour (a triangle with a
  // vertex on each edge), CGAL's triangulation below finds a split without zero-area triangles.
  if (convex) {
    for (std::size_t s = 0; s < n; ++s)
      if (!flat[s] && !flat[(s + 1) % n] && !flat[(s + n - 1) % n]) {
        std::vector<int> rotated(n);
        for (std::size_t i = 0; i < n; ++i) rotated[i] = corners[(s + i) % n];
        fan(rotated.data(), n, tri);
        return;
      }
  }
  // A concave quad (a dart): the diagonal from its one reflex corner lies inside it.
  if (n == 4 && reflex_corners == 1) {
    const int rotated[4] = {corners[reflex], corners[(reflex + 1) % 4], corners[(reflex + 2) % 4], corners[(reflex + 3) % 4]};
    fan(rotated, 4, tri);
    return;
  }
  // A concave polygon: the fan may leave it and cross itself (an L-shaped face split from a corner
  // that does not see the others). CGAL fills it by a constrained Delaunay triangulation in its
  // best-fit plane, falling back to its 3D search for polygons far from planar.
  std::vector<Kernel::Point_3> points;
  points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = point(i);
    points.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<CGAL::Triple<int, int, int>> triangles;
  // Never the cubic fallback (all triangulations of a far-from-planar polygon): O(n^3) turned a
  // file with one polygon of a few thousand corners into minutes of reading.
  CGAL::Polygon_mesh_processing::triangulate_hole_polyline(
      points, std::back_inserter(triangles),
      CGAL::parameters::use_2d_constrained_delaunay_triangulation(true).do_not_use_cubic_algorithm(true));
  if (triangles.size() != n - 2) {  // nothing found (a polygon that crosses itself): keep the file's own split
    fan(corners, n, tri);
    return;
  }
  // CGAL returns each triangle as (i < m < k), which follows the polygon's corner order, so the
  // triangles are consistently oriented with it. (Flipping any whose normal disagreed with the
  // Newell normal broke that on warped polygons: a steep triangle came out alone reversed.)
  for (const auto& t : triangles) tri.insert(tri.end(), {corners[t.first], corners[t.second], corners[t.third]});
}

}  // namespace unfold::io::detail
