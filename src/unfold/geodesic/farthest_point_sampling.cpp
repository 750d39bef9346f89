#include "unfold/geodesic/farthest_point_sampling.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "unfold/common/error.hpp"
#include "unfold/geodesic/heat_geodesics.hpp"

namespace unfold::geodesic {

FarthestPointSampling farthest_point_sampling(int vertex_count, int count, int first,
                                              const SourceDistances& distance_from) {
  if (first < 0 || first >= vertex_count)
    throw Error(fmt::format("farthest-point sampling: first vertex {} out of range (mesh has {} vertices)", first,
                            vertex_count));
  if (count < 1) throw Error(fmt::format("farthest-point sampling: sample count {} must be positive", count));
  const double inf = std::numeric_limits<double>::infinity();
  FarthestPointSampling result;
  std::vector<char> chosen(vertex_count, 0);
  // nearest[v]: distance from v to its nearest sample so far (+inf: unreachable from `first`).
  Eigen::VectorXd nearest = Eigen::VectorXd::Constant(vertex_count, inf);
  std::vector<Eigen::VectorXd> rows;  // distances from each sample to the samples before it
  int next = first;
  while (next >= 0) {
    const int k = static_cast<int>(result.samples.size());
    result.samples.push_back(next);
    chosen[next] = 1;
    const Eigen::VectorXd d = distance_from(next);
    if (d.size() != vertex_count) throw Error("farthest-point sampling: distance vector has the wrong size");
    Eigen::VectorXd row(k);
    for (int j = 0; j < k; ++j) row[j] = d[result.samples[j]];
    rows.push_back(std::move(row));
    for (int v = 0; v < vertex_count; ++v)
      if (std::isfinite(d[v]) && !(d[v] >= nearest[v])) nearest[v] = d[v];
    // The next sample: largest finite nearest-distance among unchosen vertices, lowest index on ties.
    int best = -1;
    for (int v = 0; v < vertex_count; ++v)
      if (!chosen[v] && std::isfinite(nearest[v]) && (best < 0 || nearest[v] > nearest[best])) best = v;
    result.radius = best < 0 ? 0.0 : nearest[best];
    next = static_cast<int>(result.samples.size()) < count ? best : -1;
  }
  const int k = static_cast<int>(result.samples.size());
  result.distances = Eigen::MatrixXd::Zero(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < i; ++j) result.distances(i, j) = result.distances(j, i) = rows[i][j];
  return result;
}

FarthestPointSampling farthest_point_sampling(const HeatGeodesics& heat, int count, int first) {
  return farthest_point_sampling(heat.vertex_count(), count, first, [&heat](int s) { return heat.distances(s); });
}

std::vector<int> farthest_point_samples(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int count, int first) {
  const HeatGeodesics heat(V, F);
  if (first == -1) first = heat.components().largest_component_vertex();
  if (first == -1) throw Error("farthest-point sampling: the surface has no usable triangle");
  return farthest_point_sampling(heat, count, first).samples;
}

int farthest_finite(const Eigen::VectorXd& d) {
  int best = -1;
  for (Eigen::Index v = 0; v < d.size(); ++v)
    if (std::isfinite(d[v]) && (best < 0 || d[v] > d[best])) best = static_cast<int>(v);
  return best;
}

DiameterEstimate farthest_point_diameter(int start, const SourceDistances& distance_from, int sweeps) {
  DiameterEstimate e;
  e.a = e.b = start;
  int source = start;
  for (int s = 0; s < std::max(2, sweeps); ++s) {
    const Eigen::VectorXd d = distance_from(source);
    ++e.solves;
    const int far = farthest_finite(d);
    if (far < 0 || !(d[far] > e.length)) break;
    e.length = d[far];
    e.a = source;
    e.b = far;
    source = far;
  }
  return e;
}

DiameterEstimate heat_geodesic_diameter(const HeatGeodesics& heat, int sweeps) {
  const int start = heat.components().largest_component_vertex();
  if (start < 0) return {};
  return farthest_point_diameter(start, [&heat](int s) { return heat.distances(s); }, sweeps);
}

double heat_geodesic_diameter(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int sweeps) {
  return heat_geodesic_diameter(HeatGeodesics(V, F), sweeps).length;
}

}  // namespace unfold::geodesic
