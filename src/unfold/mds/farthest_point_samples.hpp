#pragma once
// Farthest-point sampling driven by a geodesic-distance callback (local to the MDS stage; the
// distance rows it gathers are exactly the landmark-to-all distances MDS needs next).
#include <Eigen/Core>
#include <vector>

#include "unfold/common/source_distances.hpp"

namespace unfold::mds {

/// The chosen samples and their landmark-to-candidate distance rows (what landmark MDS needs next).
struct FarthestPointSamples {
  std::vector<int> ids;             ///< chosen vertices, in the order chosen
  std::vector<int> candidates;      ///< the candidate vertices, sorted ascending (the columns below)
  std::vector<int> sample_columns;  ///< sample_columns[k] = position of ids[k] in candidates
  /// ids.size() x candidates.size(): entry (k, j) = geodesics(ids[k])[candidates[j]], negatives
  /// clamped to 0 (the landmark-to-all matrix of landmark_mds, with sample_columns as landmark ids).
  Eigen::MatrixXd distances;
};

/// Picks up to `count` of the `candidates` (vertex ids in [0, n), any order, duplicates ignored;
/// empty = all n) by farthest-point sampling: a start vertex is drawn from the sorted candidates
/// with std::mt19937(seed) (as rng() % size, portable), the first sample is the candidate farthest
/// from it, and each next sample is the candidate maximizing the distance to its nearest chosen
/// sample (ties: lowest id). Stops early when every candidate is at distance 0 from the samples.
/// Calls `geodesics` (which must return n-vectors) once per sample plus once for the start.
/// Distances are only read at candidate vertices; a non-finite one there throws unfold::Error, as
/// does a callback result of the wrong size. Memory O(count * candidates).
FarthestPointSamples farthest_point_samples(int n, int count, const SourceDistances& geodesics, unsigned seed,
                                            const std::vector<int>& candidates = {});

}  // namespace unfold::mds
