// Tests of the shared-nearest-neighbour re-ranking (src/unfold/retrieval/shared_neighbours),
// against a direct evaluation of its formula with std::set and a full sort.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include "test_helpers.hpp"
#include "unfold/retrieval/shared_neighbours.hpp"

using unfold::testing::error_of;
using namespace unfold::retrieval;

namespace {

/// Distances between random points in the plane (symmetric, diagonal 0, no ties).
Eigen::MatrixXf random_distances(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::MatrixXd P(n, 2);
  for (int i = 0; i < n; ++i) P.row(i) << u(rng), u(rng);
  Eigen::MatrixXf D(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) D(i, j) = static_cast<float>((P.row(i) - P.row(j)).norm());
  return D;
}

/// The k nearest of `row` among all indices but those in `skip`, by a full sort.
std::set<int> nearest(const Eigen::MatrixXf& D, int row, int k, const std::set<int>& skip) {
  std::vector<int> idx;
  for (int j = 0; j < D.cols(); ++j)
    if (!skip.count(j)) idx.push_back(j);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return D(row, a) < D(row, b); });
  idx.resize(std::min<std::size_t>(k, idx.size()));
  return {idx.begin(), idx.end()};
}

}  // namespace

TEST(SharedNeighbours, BenchmarkMatrixFollowsTheFormula) {
  const int n = 23;
  const Eigen::MatrixXf D = random_distances(n, 7);
  for (const int k : {1, 4, 9}) {
    const SharedNeighbourOptions options{k, 0.6};
    const Eigen::MatrixXf R = shared_neighbour_matrix(D, options);
    for (int q = 0; q < n; ++q) {
      EXPECT_EQ(R(q, q), 0.0f);
      const std::set<int> Kq = nearest(D, q, k, {q});
      for (int j = 0; j < n; ++j) {
        if (j == q) continue;
        // K_j leaves out j itself and the query.
        std::set<int> Nj = nearest(D, j, k, {j, q});
        Nj.insert(j);
        int shared = 0;
        for (const int m : Kq) shared += static_cast<int>(Nj.count(m));
        const double expected = D(q, j) * (1 - 0.6 * shared / (k + 1.0));
        EXPECT_NEAR(R(q, j), expected, 1e-6) << "k " << k << " q " << q << " j " << j;
        EXPECT_LE(R(q, j), D(q, j) + 1e-7);
        EXPECT_GE(R(q, j), (1 - 0.6) * D(q, j) - 1e-7);
      }
    }
  }
}

TEST(SharedNeighbours, OutsideQueryUsesEveryDatabaseShape) {
  const int n = 17, k = 5;
  const Eigen::MatrixXf D = random_distances(n + 1, 3);
  // Shape n is the query; the database is shapes 0..n-1.
  const Eigen::MatrixXf Ddb = D.topLeftCorner(n, n);
  std::vector<double> d(n);
  for (int j = 0; j < n; ++j) d[j] = D(n, j);
  const auto lists = nearest_neighbour_lists(Ddb, k + 1);
  const auto r = shared_neighbour_distances(d, lists, {k, 0.5});
  const std::set<int> Kq = nearest(D.bottomRows(1), 0, k, {n});
  for (int j = 0; j < n; ++j) {
    std::set<int> Nj = nearest(Ddb, j, k, {j});
    Nj.insert(j);
    int shared = 0;
    for (const int m : Kq) shared += static_cast<int>(Nj.count(m));
    EXPECT_NEAR(r[j], d[j] * (1 - 0.5 * shared / (k + 1.0)), 1e-9) << j;
  }
}

TEST(SharedNeighbours, SharedNeighboursLiftAClassAboveACloserStranger) {
  // Two tight groups {0,1,2,3} and {4,5,6,7}; shape 3 is a loose member of group A, and stranger 4
  // is a little nearer to query 0 than 3 is. With k = 3, 3 shares 0's neighbours, 4 only itself.
  const int n = 8;
  Eigen::MatrixXf D = Eigen::MatrixXf::Constant(n, n, 1.0f);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) D(i, j) = 0.1f;
  for (int i = 4; i < 8; ++i)
    for (int j = 4; j < 8; ++j) D(i, j) = 0.1f;
  for (int i = 0; i < 3; ++i) D(i, 3) = D(3, i) = 0.5f;
  D(0, 4) = D(4, 0) = 0.45f;
  for (int i = 0; i < n; ++i) D(i, i) = 0;
  const Eigen::MatrixXf R = shared_neighbour_matrix(D, {3, 0.5});
  // D ranks 4 before 3 for query 0 (0.45 < 0.5); the shared votes must reverse that.
  EXPECT_LT(R(0, 3), R(0, 4));
}

TEST(SharedNeighbours, ListsAndErrors) {
  const Eigen::MatrixXf D = random_distances(6, 1);
  const auto lists = nearest_neighbour_lists(D, 10);
  ASSERT_EQ(lists.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(lists[i].size(), 5u);
    EXPECT_EQ(std::count(lists[i].begin(), lists[i].end(), i), 0);
    for (int m = 1; m < 5; ++m) EXPECT_LE(D(i, lists[i][m - 1]), D(i, lists[i][m]));
  }
  // k larger than the database: capped, still the formula's bounds.
  const Eigen::MatrixXf R = shared_neighbour_matrix(D, {50, 0.5});
  EXPECT_TRUE(((R.array() <= D.array() + 1e-7f) && (R.array() >= 0.5f * D.array() - 1e-7f)).all());
  EXPECT_NE(error_of([&] { shared_neighbour_matrix(D, {0, 0.5}); }).find("k must be at least 1"), std::string::npos);
  EXPECT_NE(error_of([&] { shared_neighbour_matrix(D, {3, 1.0}); }).find("weight must be in [0, 1)"), std::string::npos);
  std::vector<double> d(6, 1.0);
  EXPECT_NE(error_of([&] { shared_neighbour_distances(d, nearest_neighbour_lists(D, 2), {3, 0.5}); })
                .find("a neighbour list has 2 entries, 3 needed"),
            std::string::npos);
  EXPECT_NE(error_of([&] { shared_neighbour_distances(d, nearest_neighbour_lists(D, 3), {3, 0.5}, 0); })
                .find("a neighbour list has 3 entries, 4 needed"),
            std::string::npos);
  EXPECT_NE(error_of([&] { shared_neighbour_distances({1.0, 2.0}, lists, {3, 0.5}); }).find("2 distances but 6"),
            std::string::npos);
  EXPECT_NE(error_of([&] { shared_neighbour_distances(d, lists, {3, 0.5}, 6); }).find("query index 6"),
            std::string::npos);
  // Lists read from a damaged database: an entry outside it (it was read out of bounds).
  auto damaged = lists;
  damaged[2][1] = 6;
  EXPECT_NE(error_of([&] { shared_neighbour_distances(d, damaged, {3, 0.5}); }).find("names shape 6 of 6"),
            std::string::npos);
  EXPECT_NE(error_of([&] { nearest_neighbour_lists(Eigen::MatrixXf::Zero(2, 3), 1); }).find("2 x 3"), std::string::npos);
}
