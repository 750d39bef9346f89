#pragma once
// Checks a triangle surface for the defects that stop or spoil an unfolding (Sec. 3 needs a
// closed, manifold, consistently oriented surface to tetrahedralize), so commands can name the
// problem in one line before any work is done.
#include <Eigen/Core>
#include <string>

namespace unfold::io {

/// Counts of every defect check_surface() looks for in a triangle surface (0 = none).
struct SurfaceDefects {
  int vertices = 0, faces = 0;  ///< the surface's sizes, n and m
  int non_finite_vertices = 0;     ///< vertices with a NaN or infinite coordinate
  int out_of_range_faces = 0;      ///< faces with an index outside 0..vertices-1
  int unreferenced_vertices = 0;   ///< vertices no face uses
  int duplicate_vertices = 0;      ///< referenced vertices at exactly the position of a lower-index one
  int repeated_index_faces = 0;    ///< faces using one vertex twice
  int zero_area_faces = 0;         ///< other faces with area <= 1e-12 (bounding-box diagonal)^2
  double bbox_diagonal = 0;        ///< of the finite vertices, in the input's units; a defect outside
                                   ///< [kMinSupportedExtent, kMaxSupportedExtent] (common/coordinate_range.hpp)
  int duplicate_faces = 0;         ///< faces with the vertex set of an earlier face
  int boundary_edges = 0;          ///< edges of one face only (open surface)
  int non_manifold_edges = 0;      ///< edges of more than two faces
  int non_manifold_vertices = 0;   ///< vertices whose faces form more than one fan (not counting open fans at a boundary)
  int misoriented_edges = 0;       ///< two-face edges both faces traverse in the same direction
  int components = 0;              ///< connected components of the faces (sharing a vertex)

  /// No defect at all (one component, closed, manifold, oriented, no degenerate or duplicate data,
  /// a supported size).
  bool clean() const;
  /// One line naming every defect with its count, e.g. "open surface (4 boundary edges), 2
  /// components"; "no defects" when clean.
  std::string describe() const;
};

/// True when the triangle (pa, pb, pc) has an area of at most 1e-12 times diagonal^2 (the
/// surface's bounding-box diagonal, > 0; same units as the points): check_surface's zero-area
/// faces. Scaled before the cross product, so it holds at any supported extent.
bool is_zero_area_triangle(const Eigen::Vector3d& pa, const Eigen::Vector3d& pb, const Eigen::Vector3d& pc,
                           double diagonal);

/// Checks V (n x 3) and F (m x 3, 0-based). Never throws on bad content: every problem is counted
/// (it throws unfold::Error only for matrices of other shapes).
/// Time O(n log n + m log m), memory O(n + m).
SurfaceDefects check_surface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

}  // namespace unfold::io
