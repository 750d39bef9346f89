#pragma once
// The 66 viewpoints of CM-BOF [Lian et al. 2010] and the 24 rotations of the octahedral group
// acting on them, for clock matching: two shapes are compared under every rotation that maps the
// coordinate axes (the principal axes after pose normalization) onto signed coordinate axes.
#include <Eigen/Core>
#include <array>
#include <vector>

namespace unfold::descriptor {

/// Number of CM-BOF views.
inline constexpr int kCmbofViews = 66;

/// Unit vectors (66 x 3) to the vertices of an octahedron subdivided twice, every new vertex being
/// the midpoint of an edge projected to the unit sphere. Order:
///   0..5   the octahedron: +x, -x, +y, -y, +z, -z;
///   6..17  level 1: normalize(u_i + u_j) for the 12 octahedron edges (i, j), i < j not antipodal,
///          in lexicographic order of (i, j);
///   18..65 level 2: normalize(u_i + u_j) for the 48 edges (i, j), i < j, of the once-subdivided
///          sphere on vertices 0..17 (an octahedron vertex with the midpoint of an edge at it, and
///          the midpoints of two edges of one octahedron face), in lexicographic order of (i, j).
/// Deterministic: the same bits on every call.
Eigen::Matrix<double, 66, 3> cmbof_viewpoints();

/// The 24 proper rotations R of the octahedral group (signed permutation matrices with det +1),
/// as 3 x 3 matrices. Order: axis permutations sigma in lexicographic order, then sign patterns
/// (s_x, s_y, s_z) in binary order (+ before -), keeping det +1; R e_i = s_i e_sigma(i). Entry 0 is
/// the identity.
std::vector<Eigen::Matrix3d> cmbof_rotations();

/// The permutations of the viewpoints induced by cmbof_rotations(): perm[k][v] = index of
/// R_k * viewpoint v in cmbof_viewpoints() (exact: computed combinatorially from the subdivision;
/// the geometric match is within rounding, 1e-15). Entry 0 is the identity.
std::vector<std::array<int, 66>> cmbof_view_permutations();

/// Picture-up vectors (66 x 3, unit, orthogonal to their viewpoint) that follow the rotations:
/// for every k and v, up(perm[k][v]) equals R_k up(v) up to a rotation about viewpoint perm[k][v]
/// by a multiple of 90 degrees (which maps the pixel grid onto itself). So the depth images of a
/// shape turned by R_k are the images of the shape, permuted and turned by multiples of 90
/// degrees in the picture plane. Built per orbit (the 6 axes, the 12 level-1 viewpoints, and two
/// orbits of 24 at level 2): its first viewpoint v in index order gets +z made orthogonal to it
/// (+y for +-z), every other viewpoint w of the orbit R_k up(v) for the first rotation k that maps
/// v onto w.
Eigen::Matrix<double, 66, 3> cmbof_view_up_vectors();

}  // namespace unfold::descriptor
