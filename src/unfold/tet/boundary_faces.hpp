#pragma once
// The surface of a tet mesh.
#include <Eigen/Core>

namespace unfold::tet {

/// The boundary of the tet mesh T (k x 4, positively oriented: det[b-a, c-a, d-a] > 0, as
/// tetrahedralize returns it): every tet face no other tet shares, oriented outward, m x 3, in the
/// order of the tets. O(k log k).
Eigen::MatrixXi boundary_faces(const Eigen::MatrixXi& T);

/// True when F and G (m x 3 each) hold the same oriented triangles, in any order and with any
/// cyclic rotation of a triangle's corners (a flipped triangle differs).
bool same_oriented_triangles(const Eigen::MatrixXi& F, const Eigen::MatrixXi& G);

}  // namespace unfold::tet
