#include "unfold/retrieval/shared_neighbours.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "unfold/common/error.hpp"

namespace unfold::retrieval {
namespace {

/// The `count` indices of `values` (excluding `skip`) with the smallest values, ascending, ties by index.
template <class Value>
std::vector<int> smallest(const Value& value, int n, int count, int skip) {
  std::vector<int> idx;
  idx.reserve(n);
  for (int j = 0; j < n; ++j)
    if (j != skip) idx.push_back(j);
  const auto less = [&](int a, int b) { return value(a) < value(b) || (value(a) == value(b) && a < b); };
  const auto keep = std::min<std::size_t>(count, idx.size());
  std::partial_sort(idx.begin(), idx.begin() + keep, idx.end(), less);
  idx.resize(keep);
  return idx;
}

}  // namespace

void check_options(const SharedNeighbourOptions& options) {
  if (options.neighbours < 1)
    throw Error(fmt::format("shared neighbours: k must be at least 1 (got {})", options.neighbours));
  if (!(options.weight >= 0 && options.weight < 1))
    throw Error(fmt::format("shared neighbours: the weight must be in [0, 1) (got {})", options.weight));
}

std::vector<std::vector<int>> nearest_neighbour_lists(const Eigen::MatrixXf& D, int count) {
  if (D.rows() != D.cols()) throw Error(fmt::format("nearest neighbours: distance matrix is {} x {}", D.rows(), D.cols()));
  if (count < 0) throw Error(fmt::format("nearest neighbours: negative count {}", count));
  const int n = static_cast<int>(D.rows());
  std::vector<std::vector<int>> lists(n);
  tbb::parallel_for(0, n, [&](int i) { lists[i] = smallest([&](int j) { return D(i, j); }, n, count, i); });
  return lists;
}

std::vector<double> shared_neighbour_distances(const std::vector<double>& d, const std::vector<std::vector<int>>& lists,
                                               const SharedNeighbourOptions& options, int query_index) {
  check_options(options);
  const int n = static_cast<int>(d.size());
  if (static_cast<int>(lists.size()) != n)
    throw Error(fmt::format("shared neighbours: {} distances but {} neighbour lists", n, lists.size()));
  if (query_index < -1 || query_index >= n)
    throw Error(fmt::format("shared neighbours: query index {} outside 0..{}", query_index, n - 1));
  // Every K has the same size k, whether or not the query is a database shape.
  const int others = n - 1 - (query_index >= 0 ? 1 : 0);
  const int k = std::min(options.neighbours, std::max(others, 0));
  std::vector<double> out = d;
  if (k == 0) return out;
  // A database query drops itself from the lists, so it needs one more.
  const int needed = query_index >= 0 ? std::min(k + 1, n - 1) : k;
  for (const auto& list : lists) {
    if (static_cast<int>(list.size()) < needed)
      throw Error(fmt::format("shared neighbours: a neighbour list has {} entries, {} needed", list.size(), needed));
    // Stored lists come from a database file: an index outside it would be read out of bounds.
    for (const int m : list)
      if (m < 0 || m >= n) throw Error(fmt::format("shared neighbours: a neighbour list names shape {} of {}", m, n));
  }
  std::vector<char> in_query_neighbours(n, 0);
  for (const int m : smallest([&](int j) { return d[j]; }, n, k, query_index)) in_query_neighbours[m] = 1;
  for (int j = 0; j < n; ++j) {
    if (j == query_index) {
      out[j] = 0;
      continue;
    }
    int shared = in_query_neighbours[j];
    int taken = 0;
    for (const int m : lists[j]) {
      if (taken == k) break;
      if (m == query_index) continue;
      shared += in_query_neighbours[m];
      ++taken;
    }
    out[j] = d[j] * (1 - options.weight * shared / (k + 1.0));
  }
  return out;
}

Eigen::MatrixXf shared_neighbour_matrix(const Eigen::MatrixXf& D, const SharedNeighbourOptions& options) {
  check_options(options);
  const int n = static_cast<int>(D.rows());
  const auto lists = nearest_neighbour_lists(D, options.neighbours + 1);
  Eigen::MatrixXf R(n, n);
  tbb::parallel_for(0, n, [&](int q) {
    std::vector<double> row(n);
    for (int j = 0; j < n; ++j) row[j] = D(q, j);
    const auto r = shared_neighbour_distances(row, lists, options, q);
    for (int j = 0; j < n; ++j) R(q, j) = static_cast<float>(r[j]);
  });
  return R;
}

}  // namespace unfold::retrieval
