#pragma once
// Which elements use each vertex, in compressed rows (CSR): the vertex -> tets, vertex -> edges
// tables that walks over a mesh need, built in O(n + m) without a vector per vertex.
#include <Eigen/Core>
#include <compare>
#include <vector>

namespace unfold {

/// Vertex -> elements table: the elements using vertex i are elements[offsets[i] .. offsets[i + 1]),
/// in increasing order.
struct Incidence {
  std::vector<int> offsets;   ///< n + 1
  std::vector<int> elements;  ///< row indices into the element matrix

  int begin(int i) const { return offsets[i]; }
  int end(int i) const { return offsets[i + 1]; }
  int count(int i) const { return offsets[i + 1] - offsets[i]; }
};

/// For every vertex 0 .. n-1, the rows of M (m x k vertex indices in [0, n): tets, faces, edges)
/// that contain it. An edge list E (e x 2) gives vertex -> incident edges.
Incidence vertex_incidence(int n, const Eigen::MatrixXi& M);

/// used[i] = 1 if some row of M (m x k vertex indices: tets, faces) contains vertex i, else 0;
/// n entries. Indices outside [0, n) are skipped (Steiner points past the input's vertices,
/// faces not yet checked).
std::vector<char> used_vertices(int n, const Eigen::MatrixXi& M);

/// An undirected edge (a <= b; a == b only for a face that repeats a vertex) of a triangle mesh and the number of faces that use it: 1 on a
/// boundary, 2 inside a manifold surface, more on a non-manifold edge.
struct FaceEdge {
  int a = 0, b = 0;
  int faces = 0;
  auto operator<=>(const FaceEdge&) const = default;
};

/// The undirected edges of the triangles F (m x 3, any indices), each once, sorted by (a, b), with
/// their face counts. O(m log m).
std::vector<FaceEdge> face_edges(const Eigen::MatrixXi& F);

/// The face count of edge {a, b} (either order) in `edges` (sorted, from face_edges); 0 when no
/// face uses it. O(log e).
int faces_using_edge(const std::vector<FaceEdge>& edges, int a, int b);

}  // namespace unfold
