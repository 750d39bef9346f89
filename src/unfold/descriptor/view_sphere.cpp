#include "unfold/descriptor/view_sphere.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

namespace unfold::descriptor {
namespace {

/// Octahedron vertex i = 2 * axis + (negative ? 1 : 0).
Eigen::Vector3d octahedron_vertex(int i) {
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  u(i / 2) = (i % 2 == 0) ? 1.0 : -1.0;
  return u;
}

bool antipodal(int i, int j) { return i / 2 == j / 2; }

/// The subdivision, combinatorially: vertex v >= 6 is the midpoint of the edge parent[v].
struct Subdivision {
  std::vector<std::pair<int, int>> parent;  // 66 entries; (-1, -1) for the octahedron
  std::map<std::pair<int, int>, int> index_of_edge;
};

const Subdivision& subdivision() {
  static const Subdivision s = [] {
    Subdivision d;
    d.parent.assign(6, {-1, -1});
    // Level 1: the octahedron edges.
    for (int i = 0; i < 6; ++i)
      for (int j = i + 1; j < 6; ++j)
        if (!antipodal(i, j)) {
          d.index_of_edge[{i, j}] = static_cast<int>(d.parent.size());
          d.parent.push_back({i, j});
        }
    // Level 2: edges of the once-subdivided octahedron on vertices 0..17.
    auto level1_edge = [&](int a, int b) {  // a < b, both in 0..17
      if (a < 6 && b < 6) return false;
      if (a < 6) {  // octahedron vertex and a midpoint: adjacent iff a is an end of that edge
        const auto [i, j] = d.parent[b];
        return a == i || a == j;
      }
      // Two midpoints: adjacent iff the edges share one end and the other ends are not antipodal
      // (then the three ends form a face).
      const auto [i, j] = d.parent[a];
      const auto [k, l] = d.parent[b];
      int shared = -1, x = -1, y = -1;
      if (i == k) shared = i, x = j, y = l;
      else if (i == l) shared = i, x = j, y = k;
      else if (j == k) shared = j, x = i, y = l;
      else if (j == l) shared = j, x = i, y = k;
      return shared >= 0 && !antipodal(x, y);
    };
    for (int a = 0; a < 18; ++a)
      for (int b = a + 1; b < 18; ++b)
        if (level1_edge(a, b)) {
          d.index_of_edge[{a, b}] = static_cast<int>(d.parent.size());
          d.parent.push_back({a, b});
        }
    if (d.parent.size() != 66) throw std::logic_error("cmbof view sphere: wrong subdivision");
    return d;
  }();
  return s;
}

struct SignedPermutation {
  std::array<int, 3> sigma;  // R e_a = sign[a] e_sigma[a]
  std::array<int, 3> sign;
};

const std::vector<SignedPermutation>& rotations() {
  static const std::vector<SignedPermutation> r = [] {
    std::vector<SignedPermutation> out;
    std::array<int, 3> sigma = {0, 1, 2};
    do {
      // Parity of sigma.
      int inversions = 0;
      for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) inversions += sigma[a] > sigma[b];
      for (int bits = 0; bits < 8; ++bits) {
        // bit a (from the most significant: x, y, z) set = negative sign.
        std::array<int, 3> sign = {(bits & 4) ? -1 : 1, (bits & 2) ? -1 : 1, (bits & 1) ? -1 : 1};
        const int det = (inversions % 2 == 0 ? 1 : -1) * sign[0] * sign[1] * sign[2];
        if (det == 1) out.push_back({sigma, sign});
      }
    } while (std::next_permutation(sigma.begin(), sigma.end()));
    return out;
  }();
  return r;
}

}  // namespace

Eigen::Matrix<double, 66, 3> cmbof_viewpoints() {
  const Subdivision& d = subdivision();
  Eigen::Matrix<double, 66, 3> P;
  for (int v = 0; v < 66; ++v) {
    Eigen::Vector3d u;
    if (v < 6) {
      u = octahedron_vertex(v);
    } else {
      const auto [a, b] = d.parent[v];
      u = (P.row(a) + P.row(b)).transpose();
      u /= u.norm();
    }
    P.row(v) = u.transpose();
  }
  return P;
}

std::vector<Eigen::Matrix3d> cmbof_rotations() {
  std::vector<Eigen::Matrix3d> out;
  for (const SignedPermutation& r : rotations()) {
    Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
    for (int a = 0; a < 3; ++a) R(r.sigma[a], a) = r.sign[a];
    out.push_back(R);
  }
  return out;
}

std::vector<std::array<int, 66>> cmbof_view_permutations() {
  const Subdivision& d = subdivision();
  std::vector<std::array<int, 66>> out;
  for (const SignedPermutation& r : rotations()) {
    std::array<int, 66> perm{};
    for (int v = 0; v < 6; ++v) {
      const int axis = v / 2;
      const int sign = (v % 2 == 0 ? 1 : -1) * r.sign[axis];
      perm[v] = 2 * r.sigma[axis] + (sign < 0 ? 1 : 0);
    }
    for (int v = 6; v < 66; ++v) {  // parents have smaller indices, so are already mapped
      int a = perm[d.parent[v].first], b = perm[d.parent[v].second];
      if (a > b) std::swap(a, b);
      perm[v] = d.index_of_edge.at({a, b});
    }
    out.push_back(perm);
  }
  return out;
}

Eigen::Matrix<double, 66, 3> cmbof_view_up_vectors() {
  const Eigen::Matrix<double, 66, 3> P = cmbof_viewpoints();
  const auto R = cmbof_rotations();
  const auto perms = cmbof_view_permutations();
  Eigen::Matrix<double, 66, 3> up;
  std::array<bool, 66> done{};
  for (int v = 0; v < 66; ++v) {
    if (done[v]) continue;
    const Eigen::Vector3d t = P.row(v).transpose();
    const Eigen::Vector3d a = std::abs(t.z()) > 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d u = (a - a.dot(t) * t).normalized();
    for (std::size_t k = 0; k < perms.size(); ++k) {
      const int w = perms[k][v];
      if (done[w]) continue;
      up.row(w) = (R[k] * u).transpose();
      done[w] = true;
    }
  }
  return up;
}

}  // namespace unfold::descriptor
