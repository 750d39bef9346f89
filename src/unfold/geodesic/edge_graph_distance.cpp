#include "unfold/geodesic/edge_graph_distance.hpp"

#include <algorithm>
#include <limits>
#include <utility>

#include "unfold/common/error.hpp"
#include "unfold/common/incidence.hpp"
#include "unfold/common/shortest_paths.hpp"

namespace unfold::geodesic {
namespace {

// The undirected edges of F (each once) with their Euclidean lengths, and vertex -> edges.
struct EdgeGraph {
  Eigen::MatrixXi E;
  Eigen::VectorXd lengths;
  Incidence edges_of;
};

EdgeGraph build_edge_graph(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  // Bad indices would write outside the incidence lists below.
  if (F.size() > 0 && (F.cols() != 3 || F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))
    throw Error("edge graph: F must be m x 3 with vertex indices in 0.." + std::to_string(V.rows() - 1));
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<size_t>(F.rows()) * 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  EdgeGraph g;
  g.E.resize(static_cast<Eigen::Index>(edges.size()), 2);
  g.lengths.resize(static_cast<Eigen::Index>(edges.size()));
  for (size_t e = 0; e < edges.size(); ++e) {
    g.E(e, 0) = edges[e].first;
    g.E(e, 1) = edges[e].second;
    g.lengths[e] = (V.row(edges[e].first) - V.row(edges[e].second)).norm();
  }
  g.edges_of = vertex_incidence(static_cast<int>(V.rows()), g.E);
  return g;
}

Eigen::VectorXd dijkstra(const EdgeGraph& g, int source) {
  return shortest_path_distances(g.edges_of, g.E, g.lengths, source);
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
