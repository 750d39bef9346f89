#pragma once
// Connected components of a triangle surface, the common ground of the geodesic solvers.
//
// Conventions shared by every geodesic function in unfold::geodesic (heat, exact, sampling):
//  * A face is *usable* when its three indices are distinct and its area is not negligible
//    (twice the area > 1e-12 times its longest edge squared). Degenerate faces are ignored.
//  * A vertex on no usable face is *unreferenced* (benchmark files do contain such vertices).
//  * Components are the classes of vertices joined by usable faces; each unreferenced vertex is
//    a component of its own with no faces.
//  * The geodesic distance from a source to a vertex of another component, or to an unreferenced
//    vertex, is +infinity; from an unreferenced source it is 0 at the source, +inf elsewhere.
#include <Eigen/Core>
#include <vector>

namespace unfold::geodesic {

/// The connected components of a triangle surface (vertices joined by faces).
struct SurfaceComponents {
  std::vector<int> label;            ///< per vertex: its component, 0 .. count-1
  std::vector<int> vertex_count;     ///< per component: number of vertices
  std::vector<int> first_vertex;     ///< per component: its lowest vertex index
  std::vector<char> referenced;      ///< per vertex: lies on a usable face
  std::vector<char> usable_face;     ///< per face: non-degenerate (see above)
  int count = 0;                     ///< number of components
  int largest = -1;                  ///< most vertices among components with faces (lowest label on ties); -1 if none

  /// Lowest vertex index of the largest component, -1 when the surface has no usable face.
  int largest_component_vertex() const { return largest < 0 ? -1 : first_vertex[largest]; }
};

/// Throws unfold::Error when F has a column count other than 3 or an index outside 0..V.rows()-1.
void check_triangle_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Components as defined above of the surface V (n x 3), F (m x 3) (checks the mesh first).
SurfaceComponents surface_components(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

}  // namespace unfold::geodesic
