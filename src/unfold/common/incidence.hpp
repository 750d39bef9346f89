#pragma once
// Which elements use each vertex, in compressed rows (CSR): the vertex -> tets, vertex -> edges
// tables that walks over a mesh need, built in O(n + m) without a vector per vertex.
#include <Eigen/Core>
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

}  // namespace unfold
