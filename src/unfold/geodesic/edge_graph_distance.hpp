#pragma once
// Geodesic distances approximated by shortest paths along mesh edges (Dijkstra).
#include <Eigen/Core>
#include <vector>

namespace unfold::geodesic {

/// Distances from `source` to every vertex along the edges of the triangles F (m x 3) of V (n x 3).
/// Unreachable vertices get +infinity.
Eigen::VectorXd edge_graph_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int source);

/// Estimate of the largest edge-path distance on the surface V (n x 3), F (m x 3), in V's units:
/// a lower bound of it, from farthest-point sweeps (each one Dijkstra run, stopping early when the
/// distance stops growing; max(2, `sweeps`) at most). The first sweep starts from whichever of 4
/// probe vertices (the first corners of faces 0, (m-1)/3, 2(m-1)/3, m-1) reaches the most
/// vertices (first on ties), so small floating parts do not hold the estimate. 0 without vertices
/// or faces.
double edge_graph_diameter(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int sweeps = 4);

}  // namespace unfold::geodesic
