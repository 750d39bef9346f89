#pragma once
// Dijkstra on an undirected graph given as an edge list: the one shortest-path routine that the
// edge-graph geodesics and the region charge's regions both use.
#include <Eigen/Core>

#include "unfold/common/incidence.hpp"

namespace unfold {

/// Shortest-path distances (n) from `source` along the edges E (e x 2, vertices in [0, n)) of
/// non-negative lengths `lengths` (e), with edges_of = vertex_incidence(n, E). Unreachable
/// vertices get +infinity; distances are in the units of `lengths`. Throws unfold::Error for a
/// source outside [0, n).
Eigen::VectorXd shortest_path_distances(const Incidence& edges_of, const Eigen::MatrixXi& E,
                                        const Eigen::VectorXd& lengths, int source);

}  // namespace unfold
