#pragma once
// Farthest-point sampling of mesh vertices by geodesic distance, and the geodesic diameter by
// farthest-point sweeps.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "unfold/common/source_distances.hpp"

namespace unfold::geodesic {

class HeatGeodesics;

/// The samples, their pairwise distances (the callback's units) and the covering radius.
struct FarthestPointSampling {
  std::vector<int> samples;  ///< distinct vertices, in selection order, samples[0] = first
  /// k x k symmetric, zero diagonal: distance between samples i and j, taken from the solve of the
  /// later-selected of the two (each pair is measured once, from one end).
  Eigen::MatrixXd distances;
  /// Covering radius after the last sample: the largest distance from a reachable vertex to its
  /// nearest sample (0 when every reachable vertex is a sample).
  double radius = 0.0;
};

/// Greedy farthest-point sampling: samples[0] = first, then repeatedly the vertex whose distance
/// to its nearest sample is largest (lowest index on ties, so deterministic whenever
/// `distance_from` is). Only vertices reachable from `first` (finite distance) are candidates, so
/// the samples stay in the component of `first`; fewer than `count` are returned when that
/// component has fewer vertices. Calls distance_from exactly samples.size() times.
/// Throws unfold::Error when `first` is out of range or count < 1.
FarthestPointSampling farthest_point_sampling(int vertex_count, int count, int first,
                                              const SourceDistances& distance_from);

/// Same with heat-method distances of a solver built once.
FarthestPointSampling farthest_point_sampling(const HeatGeodesics& heat, int count, int first);

/// The sampled vertices of the surface V (n x 3), F (m x 3) with heat-method distances (builds
/// the solver), in sampling order. first = -1 picks the
/// lowest vertex of the largest component; an unreferenced `first` is a component of its own, so
/// the result is just {first}.
std::vector<int> farthest_point_samples(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int count,
                                        int first = 0);

/// Index of the largest finite entry of d (lowest index on ties); -1 when no entry is finite.
int farthest_finite(const Eigen::VectorXd& d);

/// A geodesic diameter estimate (the callback's units) and where it was found.
struct DiameterEstimate {
  double length = 0.0;  ///< largest distance found (a lower bound of the geodesic diameter)
  int a = -1, b = -1;   ///< its end vertices
  int solves = 0;       ///< distance solves used
};

/// Geodesic diameter of the component of `start` by farthest-point sweeps: from `start` go to the
/// farthest vertex, from there to its farthest, ... until the distance stops growing or
/// max(2, sweeps) solves were made (a sweeps below 2 counts as 2: one sweep has no farthest pair). This "double sweep" is exact on paths and trees and in practice within
/// a fraction of a percent on limb-like shapes; it never overestimates (up to the distance error).
DiameterEstimate farthest_point_diameter(int start, const SourceDistances& distance_from, int sweeps = 4);

/// Heat-method geodesic diameter of the largest component (start: its lowest vertex). 0 when the
/// surface has no usable triangle.
DiameterEstimate heat_geodesic_diameter(const HeatGeodesics& heat, int sweeps = 4);
/// The same on the surface V (n x 3), F (m x 3), building the solver; its length only (V's units).
double heat_geodesic_diameter(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int sweeps = 4);

}  // namespace unfold::geodesic
