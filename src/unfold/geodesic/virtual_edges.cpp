#include "unfold/geodesic/virtual_edges.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <vector>

#include "unfold/common/error.hpp"

namespace unfold::geodesic {

Eigen::MatrixXi random_vertex_pairs(int n, int k, std::uint64_t seed) {
  if (n < 2) throw Error("virtual edges need at least 2 vertices");
  if (k < 0 || static_cast<double>(k) > 0.5 * double(n) * (n - 1)) throw Error("more virtual edges than vertex pairs");
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::set<std::pair<int, int>> seen;
  Eigen::MatrixXi E(k, 2);
  for (int e = 0; e < k;) {
    const int a = pick(rng), b = pick(rng);
    if (a == b || !seen.insert({std::min(a, b), std::max(a, b)}).second) continue;
    E.row(e++) << a, b;
  }
  return E;
}

SourceDistances short_circuited(SourceDistances base, const Eigen::MatrixXd& V,
                                       const Eigen::MatrixXi& virtual_edges) {
  if (virtual_edges.rows() == 0) return base;
  if (virtual_edges.cols() != 2 || virtual_edges.minCoeff() < 0 || virtual_edges.maxCoeff() >= V.rows())
    throw Error("virtual edges must be m x 2 vertex indices in range");
  // The distinct endpoints, their base distance rows, and the endpoint graph's shortest paths.
  std::map<int, int> slot;
  std::vector<int> endpoints;
  for (Eigen::Index e = 0; e < virtual_edges.rows(); ++e)
    for (int c = 0; c < 2; ++c)
      if (slot.emplace(virtual_edges(e, c), static_cast<int>(endpoints.size())).second)
        endpoints.push_back(virtual_edges(e, c));
  const int m = static_cast<int>(endpoints.size());
  auto rows = std::make_shared<Eigen::MatrixXd>(m, V.rows());  // rows(a, v) = d(endpoint a, v)
  for (int a = 0; a < m; ++a) rows->row(a) = base(endpoints[a]).transpose();
  Eigen::MatrixXd D(m, m);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) D(a, b) = std::min((*rows)(a, endpoints[b]), (*rows)(b, endpoints[a]));
  for (Eigen::Index e = 0; e < virtual_edges.rows(); ++e) {
    const int a = slot[virtual_edges(e, 0)], b = slot[virtual_edges(e, 1)];
    const double len = (V.row(virtual_edges(e, 0)) - V.row(virtual_edges(e, 1))).norm();
    D(a, b) = D(b, a) = std::min(D(a, b), len);
  }
  for (int c = 0; c < m; ++c)
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) D(a, b) = std::min(D(a, b), D(a, c) + D(c, b));
  auto closure = std::make_shared<Eigen::MatrixXd>(std::move(D));
  return [base = std::move(base), rows, closure, m](int source) {
    Eigen::VectorXd d = base(source);
    // Shortest path from the source to each endpoint: first leg a base geodesic, then the graph.
    Eigen::VectorXd to_endpoint(m);
    for (int a = 0; a < m; ++a) {
      double best = std::numeric_limits<double>::infinity();
      for (int b = 0; b < m; ++b) best = std::min(best, (*rows)(b, source) + (*closure)(b, a));
      to_endpoint[a] = best;
    }
    for (int a = 0; a < m; ++a) d = d.cwiseMin((to_endpoint[a] + rows->row(a).transpose().array()).matrix());
    return d;
  };
}

}  // namespace unfold::geodesic
