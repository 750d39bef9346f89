#pragma once
// Exact self-intersection test of a triangle soup (CGAL, exact predicates). Internal to the
// tetrahedralization stage; all CGAL code of the stage lives in self_intersections.cpp.
#include <Eigen/Core>
#include <utility>
#include <vector>

namespace unfold::tet {

struct SoupDefects {
  /// Pairs (f, g), f < g, of faces that intersect in more than their shared vertices/edge
  /// (touching counts: a vertex on another face, coincident vertices of different index,
  /// coplanar overlap of neighbours, duplicate faces).
  std::vector<std::pair<int, int>> intersecting_pairs;
  /// Faces whose three corners are collinear (zero area) or that repeat a vertex index.
  std::vector<int> degenerate_faces;
  bool clean() const { return intersecting_pairs.empty() && degenerate_faces.empty(); }
};

/// Finds all defects of the soup (V: n x 3, F: m x 3).
SoupDefects find_soup_defects(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Same, but only reports defects that involve at least one face with active[f] true
/// (faces near vertices that moved); much cheaper when few faces are active.
SoupDefects find_soup_defects(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                              const std::vector<char>& active);

}  // namespace unfold::tet
