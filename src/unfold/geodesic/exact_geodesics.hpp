#pragma once
// Exact polyhedral geodesic distances (CGAL::Surface_mesh_shortest_path, the Xin-Wang / MMP
// family of window propagation on the piecewise-flat surface). Seconds per source at 10K
// vertices: for checking the heat method, not for bulk use.
#include <Eigen/Core>
#include <map>
#include <memory>

#include "unfold/geodesic/surface_components.hpp"

namespace unfold::geodesic {

/// Exact distances from many sources on one surface: the components, CGAL's oriented and split
/// meshes, and the distances from each split non-manifold vertex are computed once (per
/// component, on its first source) instead of for every source. Not thread-safe (one CGAL
/// sequence tree per component, reused).
class ExactGeodesics {
 public:
  /// V (n x 3), F (m x 3). Throws unfold::Error on malformed input.
  ExactGeodesics(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);
  ~ExactGeodesics();
  ExactGeodesics(const ExactGeodesics&) = delete;
  ExactGeodesics& operator=(const ExactGeodesics&) = delete;
  /// As exact_geodesic_distances(V, F, source).
  Eigen::VectorXd distances(int source);
  /// The connected components of (V, F) that the solves keep apart (distances across are +inf).
  const SurfaceComponents& components() const { return components_; }

 private:
  struct Component;
  Component& component(int label);
  Eigen::MatrixXd V_;
  Eigen::MatrixXi F_;
  SurfaceComponents components_;
  std::map<int, std::unique_ptr<Component>> built_;
};

/// Distances (n, V's units) from `source` to every vertex of V (n x 3) along the surface F (m x 3),
/// not only along edges. Same
/// conventions as the heat method (surface_components.hpp): +inf outside the source's component
/// and for unreferenced vertices. Only the source's component is handed to CGAL; inconsistent
/// orientations are fixed and non-manifold vertices split first (CGAL orient_polygon_soup). A split
/// vertex stays one point of the surface: paths through it are found by one extra exact solve per
/// split vertex and a Dijkstra over them (cost grows with their number). An edge of three or more
/// faces is split too, but only its two end vertices join the sheets again: a path from one sheet
/// to another crosses at an end, not inside the edge, so such distances can be too long by up to
/// the edge's length (three triangles on one spine, apexes 1 from it: 2.83 for 2.0). Triangles
/// CGAL still rejects are left out. Throws unfold::Error on malformed input.
Eigen::VectorXd exact_geodesic_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int source);

}  // namespace unfold::geodesic
