#include "unfold/common/incidence.hpp"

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

}  // namespace unfold
