#pragma once
// Disjoint sets of 0..n-1 (path halving). A union keeps the smaller root, so every root is the
// lowest index of its set: labelling in index order numbers the sets by their first element.
#include <numeric>
#include <vector>

namespace unfold {

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(static_cast<std::size_t>(n)) { std::iota(parent_.begin(), parent_.end(), 0); }
  /// The root (lowest index) of a's set.
  int find(int a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  /// Joins the sets of a and b.
  void unite(int a, int b) {
    const int ra = find(a), rb = find(b);
    if (ra < rb) parent_[rb] = ra;
    else parent_[ra] = rb;
  }

 private:
  std::vector<int> parent_;
};

}  // namespace unfold
