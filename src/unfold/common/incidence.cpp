#include "unfold/common/incidence.hpp"

#include <algorithm>
#include <tuple>
#include <utility>

namespace unfold {

Incidence vertex_incidence(int n, const Eigen::MatrixXi& M) {
  Incidence out;
  out.offsets.assign(n + 1, 0);
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    for (Eigen::Index k = 0; k < M.cols(); ++k) ++out.offsets[M(r, k) + 1];
  for (int i = 0; i < n; ++i) out.offsets[i + 1] += out.offsets[i];
  out.elements.resize(out.offsets[n]);
  std::vector<int> fill(out.offsets.begin(), out.offsets.end() - 1);
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    for (Eigen::Index k = 0; k < M.cols(); ++k) out.elements[fill[M(r, k)]++] = static_cast<int>(r);
  return out;
}

std::vector<char> used_vertices(int n, const Eigen::MatrixXi& M) {
  std::vector<char> used(n, 0);
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    for (Eigen::Index k = 0; k < M.cols(); ++k)
      if (M(r, k) >= 0 && M(r, k) < n) used[M(r, k)] = 1;
  return used;
}

std::vector<FaceEdge> face_edges(const Eigen::MatrixXi& F) {
  std::vector<std::pair<int, int>> halves;
  halves.reserve(static_cast<size_t>(F.rows()) * 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) halves.emplace_back(std::minmax(F(f, k), F(f, (k + 1) % 3)));
  std::sort(halves.begin(), halves.end());
  std::vector<FaceEdge> edges;
  for (size_t i = 0; i < halves.size();) {
    size_t j = i;
    while (j < halves.size() && halves[j] == halves[i]) ++j;
    edges.push_back({halves[i].first, halves[i].second, static_cast<int>(j - i)});
    i = j;
  }
  return edges;
}

int faces_using_edge(const std::vector<FaceEdge>& edges, int a, int b) {
  const FaceEdge key{std::min(a, b), std::max(a, b), 0};
  const auto it = std::lower_bound(edges.begin(), edges.end(), key,
                                   [](const FaceEdge& x, const FaceEdge& y) { return std::tie(x.a, x.b) < std::tie(y.a, y.b); });
  return it != edges.end() && it->a == key.a && it->b == key.b ? it->faces : 0;
}

}  // namespace unfold
