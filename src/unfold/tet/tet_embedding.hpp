#pragma once
// Points located in a tet mesh by barycentric coordinates, so that a deformation of the tet mesh
// (a piecewise-linear map) carries them along: used to start a fine unfolding from a coarse one.
#include <Eigen/Core>

namespace unfold::tet {

/// Where each point sits in a tet mesh: its tet and barycentric coordinates (rows sum to 1).
/// Points outside the mesh get the tet whose smallest coordinate is the least negative among the
/// tets around their nearest mesh vertex (and those tets' vertices), i.e. they are extrapolated.
struct TetEmbedding {
  Eigen::VectorXi tet;           ///< q: tet index into T
  Eigen::MatrixXd barycentric;   ///< q x 4: weights of the tet's 4 vertices
  int outside = 0;               ///< points with a coordinate below -1e-9 (extrapolated)
};

/// Locates the rows of P (q x 3) in the tet mesh (V n x 3, T k x 4, positively oriented tets,
/// same units as P). O((n + q) log n): a kd-tree over V, then the tets around the nearest vertex.
/// Throws unfold::Error when T is empty, P has a non-finite coordinate, or the shapes or T's
/// indices do not fit.
TetEmbedding embed_in_tets(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T, const Eigen::MatrixXd& P);

/// The embedded points carried by the tet mesh's vertex positions X (n x 3): q x 3. Throws
/// unfold::Error when X lacks rows for T's vertices or the embedding names tets T lacks.
Eigen::MatrixXd map_embedded_points(const TetEmbedding& embedding, const Eigen::MatrixXi& T, const Eigen::MatrixXd& X);

}  // namespace unfold::tet
