#include "unfold/mds/farthest_point_samples.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>

#include "unfold/common/error.hpp"

namespace unfold::mds {

FarthestPointSamples farthest_point_samples(int n, int count, const SourceDistances& geodesics, unsigned seed,
                                            const std::vector<int>& candidates) {
  if (n < 0) throw Error("farthest-point sampling: negative vertex count");
  FarthestPointSamples out;
  std::vector<int>& cand = out.candidates;
  cand = candidates;
  if (cand.empty()) {
    cand.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) cand[i] = i;
  }
  std::sort(cand.begin(), cand.end());
  cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
  for (int v : cand)
    if (v < 0 || v >= n) throw Error("farthest-point sampling: candidate vertex " + std::to_string(v) + " out of range");
  const Eigen::Index c = static_cast<Eigen::Index>(cand.size());
  count = static_cast<int>(std::min<Eigen::Index>(std::max(count, 0), c));
  if (count == 0) {
    out.distances.resize(0, c);
    return out;
  }
  if (!geodesics) throw Error("farthest-point sampling: no geodesic callback");

  // Distances from `source` restricted to the candidates (c-vector), checked.
  auto gather = [&](int source) {
    const Eigen::VectorXd d = geodesics(source);
    if (d.size() != n)
      throw Error("farthest-point sampling: geodesic callback returned " + std::to_string(d.size()) +
                  " distances for " + std::to_string(n) + " vertices");
    Eigen::VectorXd g(c);
    for (Eigen::Index j = 0; j < c; ++j) {
      const double v = d[cand[j]];
      if (!std::isfinite(v))
        throw Error("farthest-point sampling: geodesic distance from vertex " + std::to_string(source) +
                    " to vertex " + std::to_string(cand[j]) + " is not finite");
      g[j] = std::max(v, 0.0);
    }
    return g;
  };
  // Column of the largest entry (ties: the lowest, i.e. the lowest vertex id).
  auto farthest = [](const Eigen::VectorXd& key) {
    Eigen::Index best = 0;
    for (Eigen::Index j = 1; j < key.size(); ++j)
      if (key[j] > key[best]) best = j;
    return best;
  };

  std::mt19937 rng(seed);
  const int start = cand[rng() % cand.size()];
  Eigen::VectorXd nearest = gather(start);
  Eigen::Index next = farthest(nearest);
  nearest.setConstant(std::numeric_limits<double>::infinity());
  Eigen::MatrixXd rows(count, c);
  for (int k = 0; k < count; ++k) {
    out.ids.push_back(cand[next]);
    out.sample_columns.push_back(static_cast<int>(next));
    const Eigen::VectorXd d = gather(cand[next]);
    rows.row(k) = d.transpose();
    nearest = nearest.cwiseMin(d);
    nearest[next] = 0;  // a sample is never chosen twice, whatever its own distance reads
    if (k + 1 < count) {
      next = farthest(nearest);
      if (!(nearest[next] > 0)) break;  // every candidate coincides with a sample
    }
  }
  if (static_cast<int>(out.ids.size()) == count)
    out.distances = std::move(rows);
  else
    out.distances = rows.topRows(static_cast<Eigen::Index>(out.ids.size()));
  return out;
}

}  // namespace unfold::mds
