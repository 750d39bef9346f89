#pragma once
// Shared-nearest-neighbour re-ranking of retrieval distances. Clock matching compares two shapes
// alone; a database also says which shapes lie among the same neighbours. A model that is near the
// query *and* shares the query's nearest database shapes is moved up:
//
//   d'(q, j) = d(q, j) (1 - w s(q, j) / (k + 1)),   s(q, j) = |K_q  intersect  ({j} u K_j)|
//
// K_q the query's k nearest database shapes, K_j the k nearest database shapes of j other than
// the query (so in a benchmark the query's own entry never votes for it), w in [0, 1). s counts
// j itself when it is one of the query's neighbours, so s <= k + 1 and d' >= (1 - w) d: a model
// far from the query cannot overtake a near one by votes alone. No labels are used; the cost is
// the database's own distance matrix, once, and O(N k) per query.
#include <Eigen/Core>
#include <vector>

namespace unfold::retrieval {

/// The shared-nearest-neighbour re-ranking: how many neighbours vote and how much.
struct SharedNeighbourOptions {
  int neighbours = 10;  ///< k (at most N - 2 are used in a benchmark of N shapes, N - 1 for an outside query)
  double weight = 0.5;  ///< w in [0, 1): how far a full vote can shrink a distance
};

/// Throws unfold::Error unless neighbours >= 1 and 0 <= weight < 1.
void check_options(const SharedNeighbourOptions& options);

/// For every shape i of the N x N distance matrix D (diagonal ignored), the indices of its
/// `count` nearest other shapes, nearest first, ties by index; fewer when N - 1 < count.
std::vector<std::vector<int>> nearest_neighbour_lists(const Eigen::MatrixXf& D, int count);

/// Re-ranked distances of one query: d[j] its distance to database shape j (N values), lists the
/// database's nearest_neighbour_lists with at least k entries each (k + 1 for a database query,
/// so that k remain when the query is dropped). query_index: the query's own index in the database (a benchmark; it is
/// left out of every K and gets distance 0), or -1 for an outside query. N values. Throws
/// unfold::Error unless there are N lists of enough entries, each in [0, N).
std::vector<double> shared_neighbour_distances(const std::vector<double>& d, const std::vector<std::vector<int>>& lists,
                                               const SharedNeighbourOptions& options, int query_index = -1);

/// The benchmark's matrix: row q is shared_neighbour_distances of D's row q with query_index q.
/// Not symmetric (K_q and K_j differ). N x N, diagonal 0.
Eigen::MatrixXf shared_neighbour_matrix(const Eigen::MatrixXf& D, const SharedNeighbourOptions& options);

}  // namespace unfold::retrieval
