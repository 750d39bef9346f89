#pragma once
// Topological noise (Sec. 4.3 of the paper): "virtual edges" between random vertex pairs, the
// short circuits of real scans (touching feet). For geodesics they are shortcuts: a path may jump
// along a virtual edge. The unfolding sees them as extra springs (energy::UnfoldingProblem).
#include <Eigen/Core>
#include <cstdint>
#include <functional>

#include "unfold/common/source_distances.hpp"

namespace unfold::geodesic {

/// k distinct pairs (i, j), i != j, of vertices 0..n-1, drawn with std::mt19937_64(seed): a k x 2
/// matrix. Throws unfold::Error when n < 2 or k exceeds the number of pairs.
Eigen::MatrixXi random_vertex_pairs(int n, int k, std::uint64_t seed);

/// The geodesic distances of `base` with the virtual edges (m x 2 vertex pairs of V, n x 3) as
/// shortcuts of length ||V_a - V_b||: the exact shortest paths in the graph of base geodesics plus
/// virtual edges. Precomputes the base distances from the 2m endpoints (2m calls) and the
/// all-pairs shortest paths among them (Floyd-Warshall, O(m^3)); then each call costs one base
/// call plus O(m n): d'(s, v) = min(d(s, v), min_a D(s, a) + d(a, v)) over endpoints a, with
/// D(s, a) the shortest path from s to a through the endpoint graph.
SourceDistances short_circuited(SourceDistances base, const Eigen::MatrixXd& V,
                                       const Eigen::MatrixXi& virtual_edges);

}  // namespace unfold::geodesic
