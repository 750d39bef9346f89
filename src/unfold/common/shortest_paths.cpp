#include "unfold/common/shortest_paths.hpp"

#include <fmt/format.h>

#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "unfold/common/error.hpp"

namespace unfold {

Eigen::VectorXd shortest_path_distances(const Incidence& edges_of, const Eigen::MatrixXi& E,
                                        const Eigen::VectorXd& lengths, int source) {
  const int n = static_cast<int>(edges_of.offsets.size()) - 1;
  if (source < 0 || source >= n) throw Error(fmt::format("shortest paths: source {} is not a vertex (0..{})", source, n - 1));
  Eigen::VectorXd d = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  d[source] = 0.0;
  queue.push({0.0, source});
  while (!queue.empty()) {
    const auto [di, i] = queue.top();
    queue.pop();
    if (di > d[i]) continue;  // a stale entry: i was reached by a shorter path since
    for (int s = edges_of.begin(i); s < edges_of.end(i); ++s) {
      const int e = edges_of.elements[s];
      const int j = E(e, 0) == i ? E(e, 1) : E(e, 0);
      const double dj = di + lengths[e];
      if (dj < d[j]) {
        d[j] = dj;
        queue.push({dj, j});
      }
    }
  }
  return d;
}

}  // namespace unfold
