#pragma once
// A symmetric N x N matrix of pairwise values computed once per unordered pair, in parallel.
#include <Eigen/Core>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>

namespace unfold::retrieval {

/// M(i, j) = M(j, i) = f(i, j) for i < j, diagonal 0. One task per row i (pairs j > i): rows
/// shrink, and oneTBB's work stealing balances them. `progress` (optional) gets (pairs done,
/// pairs in all), from any thread but never concurrently.
template <class PairFunction>
Eigen::MatrixXf symmetric_pairwise_matrix(int n, PairFunction&& f,
                                          const std::function<void(std::int64_t, std::int64_t)>& progress = {}) {
  Eigen::MatrixXf M = Eigen::MatrixXf::Zero(n, n);
  const std::int64_t total = std::int64_t(n) * (n - 1) / 2;
  std::atomic<std::int64_t> done{0};
  std::mutex progress_mutex;
  tbb::parallel_for(0, n, [&](int i) {
    for (int j = i + 1; j < n; ++j) M(i, j) = M(j, i) = static_cast<float>(f(i, j));
    const std::int64_t now = done.fetch_add(n - 1 - i) + (n - 1 - i);
    if (progress) {
      std::lock_guard lock(progress_mutex);
      progress(now, total);
    }
  });
  return M;
}

}  // namespace unfold::retrieval
