#include "unfold/geodesic/edge_graph_distance.hpp"

#include <algorithm>
#include <limits>
#include <queue>
#include <utility>

#include "unfold/common/error.hpp"

namespace unfold::geodesic {
namespace {

// Compressed adjacency (CSR) of the undirected edge graph with Euclidean edge lengths.
struct EdgeGraph {
  std::vector<int> offsets;
  std::vector<int> targets;
  std::vector<double> lengths;
};

EdgeGraph build_edge_graph(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  const int n = static_cast<int>(V.rows());
  std::vector<std::pair<int, int>> half;
  half.reserve(static_cast<size_t>(F.rows()) * 6);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      half.emplace_back(a, b);
      half.emplace_back(b, a);
    }
  std::sort(half.begin(), half.end());
  half.erase(std::unique(half.begin(), half.end()), half.end());
  EdgeGraph g;
  g.offsets.assign(n + 1, 0);
  for (const auto& [a, b] : half) ++g.offsets[a + 1];
  for (int i = 0; i < n; ++i) g.offsets[i + 1] += g.offsets[i];
  g.targets.resize(half.size());
  g.lengths.resize(half.size());
  for (size_t e = 0; e < half.size(); ++e) {
    g.targets[e] = half[e].second;
    g.lengths[e] = (V.row(half[e].first) - V.row(half[e].second)).norm();
  }
  return g;
}

Eigen::VectorXd dijkstra(const EdgeGraph& g, int source) {
  const int n = static_cast<int>(g.offsets.size()) - 1;
  Eigen::VectorXd dist = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[source] = 0.0;
  queue.emplace(0.0, source);
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[u]) continue;
    for (int e = g.offsets[u]; e < g.offsets[u + 1]; ++e) {
      const double nd = d + g.lengths[e];
      const int v = g.targets[e];
      if (nd < dist[v]) {
        dist[v] = nd;
        queue.emplace(nd, v);
      }
    }
  }
  return dist;
}

int farthest_finite(const Eigen::VectorXd& dist) {
  int best = -1;
  for (Eigen::Index i = 0; i < dist.size(); ++i)
    if (std::isfinite(dist[i]) && (best < 0 || dist[i] > dist[best])) best = static_cast<int>(i);
  return best;
}

}  // namespace

Eigen::VectorXd edge_graph_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int source) {
  if (source < 0 || source >= V.rows()) throw Error("geodesic source vertex out of range");
  return dijkstra(build_edge_graph(V, F), source);
}

double edge_graph_diameter(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int sweeps) {
  if (V.rows() == 0 || F.rows() == 0) return 0.0;
  const EdgeGraph g = build_edge_graph(V, F);
  // Start in the largest component: the component of the vertex with most reachable vertices
  // among a few probes would be costly; the first face's vertex is in the main part of every
  // benchmark mesh, and tiny floating components cannot hold the diameter of the shape.
  int source = F(0, 0);
  {
    // Prefer the component that reaches the most vertices from a handful of seeds.
    int best_count = -1;
    for (int probe = 0; probe < 4; ++probe) {
      const int seed = F((F.rows() - 1) * probe / 3, 0);
      const Eigen::VectorXd d = dijkstra(g, seed);
      const int count = static_cast<int>((d.array().isFinite()).count());
      if (count > best_count) {
        best_count = count;
        source = seed;
      }
    }
  }
  double diameter = 0.0;
  for (int s = 0; s < std::max(2, sweeps); ++s) {
    const Eigen::VectorXd d = dijkstra(g, source);
    const int far = farthest_finite(d);
    if (d[far] <= diameter) break;
    diameter = d[far];
    source = far;
  }
  return diameter;
}

}  // namespace unfold::geodesic
