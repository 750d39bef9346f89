#include "unfold/metrics/correspondence_measures.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/geodesic/farthest_point_sampling.hpp"

namespace unfold::metrics {
namespace {

double max_finite(const Eigen::VectorXd& d) {
  const int k = geodesic::farthest_finite(d);
  return k < 0 ? 0.0 : d[k];
}

}  // namespace

Distortion ground_truth_distortion(const Eigen::VectorXi& map, const Eigen::VectorXi& ground_truth,
                                   const SourceDistances& target_distances, const DistortionOptions& options) {
  if (map.size() != ground_truth.size())
    throw Error(fmt::format("distortion: the map has {} entries but the ground truth {}", map.size(),
                            ground_truth.size()));
  if (!target_distances) throw Error("distortion: no geodesic distance callback");
  if (options.max_sources < 0 || options.diameter < 0) throw Error("distortion: invalid options");

  // Source vertices with a known ground truth, then the deterministic subsample.
  std::vector<int> known;
  for (Eigen::Index i = 0; i < map.size(); ++i) {
    if (map[i] < 0) throw Error(fmt::format("distortion: map entry {} is negative", i));
    if (ground_truth[i] >= 0) known.push_back(static_cast<int>(i));
  }
  std::vector<int> sources;
  if (options.max_sources > 0 && known.size() > static_cast<size_t>(options.max_sources)) {
    sources.reserve(options.max_sources);
    for (int j = 0; j < options.max_sources; ++j)
      sources.push_back(known[static_cast<size_t>(j) * known.size() / options.max_sources]);
  } else {
    sources = std::move(known);
  }
  Distortion result;
  result.evaluated_sources = static_cast<int>(sources.size());
  if (sources.empty()) return result;

  // Group by ground-truth target vertex: one distance field per group.
  std::stable_sort(sources.begin(), sources.end(),
                   [&](int a, int b) { return ground_truth[a] < ground_truth[b]; });
  std::vector<size_t> group_begin;
  for (size_t k = 0; k < sources.size(); ++k)
    if (k == 0 || ground_truth[sources[k]] != ground_truth[sources[k - 1]]) group_begin.push_back(k);
  group_begin.push_back(sources.size());
  const size_t groups = group_begin.size() - 1;

  std::vector<double> group_max(groups, 0.0);      // largest finite distance of each field
  std::vector<Eigen::VectorXd> raw(groups);         // per group: g(ground truth, map[i]) per source
  auto evaluate_group = [&](size_t g) {
    const int origin = ground_truth[sources[group_begin[g]]];
    const Eigen::VectorXd d = target_distances(origin);
    if (origin >= d.size())
      throw Error(fmt::format("distortion: ground-truth vertex {} is not a target vertex ({} vertices)", origin,
                              d.size()));
    raw[g].resize(static_cast<Eigen::Index>(group_begin[g + 1] - group_begin[g]));
    for (size_t k = group_begin[g]; k < group_begin[g + 1]; ++k) {
      const int j = map[sources[k]];
      if (j >= d.size())
        throw Error(fmt::format("distortion: map entry {} = {} is not a target vertex ({} vertices)", sources[k], j,
                                d.size()));
      raw[g][static_cast<Eigen::Index>(k - group_begin[g])] = d[j];
    }
    group_max[g] = max_finite(d);
  };
  if (options.parallel)
    tbb::parallel_for(size_t{0}, groups, evaluate_group);
  else
    for (size_t g = 0; g < groups; ++g) evaluate_group(g);
  result.geodesic_queries = static_cast<int>(groups);

  double diameter = options.diameter;
  if (diameter <= 0.0) {
    const geodesic::DiameterEstimate sweep =
        geodesic::farthest_point_diameter(ground_truth[sources.front()], target_distances, options.diameter_sweeps);
    result.geodesic_queries += sweep.solves;
    diameter = sweep.length;
    for (double m : group_max) diameter = std::max(diameter, m);
  }
  result.diameter = diameter;

  double total = 0.0;
  for (size_t g = 0; g < groups; ++g)
    for (Eigen::Index k = 0; k < raw[g].size(); ++k) {
      const double v = raw[g][k];
      if (!std::isfinite(v)) {
        total += 1.0;
        ++result.unreachable;
      } else if (diameter > 0.0) {
        total += std::min(1.0, v / diameter);
      }
    }
  result.value = total / static_cast<double>(sources.size());
  return result;
}

double correspondence_cost(const Eigen::MatrixXd& V_source_aligned, const Eigen::MatrixXd& V_target,
                           const Eigen::VectorXi& map) {
  if (map.size() != V_source_aligned.rows())
    throw Error(fmt::format("correspondence cost: the map has {} entries for {} source vertices", map.size(),
                            V_source_aligned.rows()));
  if (map.size() == 0) return 0.0;
  if (V_source_aligned.cols() != 3 || V_target.cols() != 3) throw Error("correspondence cost: vertices must be n x 3");
  if (map.minCoeff() < 0 || map.maxCoeff() >= V_target.rows())
    throw Error("correspondence cost: map entries must be target vertex indices");
  // Round-off of an exact alignment must not turn into an arbitrary ratio of noise.
  const double diagonal = (V_target.colwise().maxCoeff() - V_target.colwise().minCoeff()).norm();
  const double zero = 1e-9 * diagonal;
  double sum = 0.0, largest = 0.0;
  for (Eigen::Index i = 0; i < map.size(); ++i) {
    double d = (V_source_aligned.row(i) - V_target.row(map[i])).norm();
    if (d <= zero) d = 0.0;
    sum += d;
    largest = std::max(largest, d);
  }
  if (!std::isfinite(sum)) throw Error("correspondence cost: non-finite coordinates");
  return largest > 0.0 ? sum / static_cast<double>(map.size()) / largest : 0.0;
}

}  // namespace unfold::metrics
