#pragma once
// Geodesic distances approximated by shortest paths along mesh edges (Dijkstra).
#include <Eigen/Core>
#include <vector>

namespace unfold::geodesic {

/// Distances from `source` to every vertex along the edges of the triangles F (m x 3) of V (n x 3).
/// Unreachable vertices get +infinity.
Eigen::VectorXd edge_graph_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int source);

/// The largest geodesic distance on the surface V (n x 3), F (m x 3) (its geodesic diameter, in
/// V's units), estimated by repeated farthest-point sweeps along edges from vertex 0 of the
/// largest component; `sweeps` >= 2.
double edge_graph_diameter(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int sweeps = 4);

}  // namespace unfold::geodesic
