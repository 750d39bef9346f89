#include <gtest/gtest.h>

#include <cstdlib>

#include <limits>
#include <random>

#include "unfold/align/closest_points.hpp"
#include "unfold/common/error.hpp"

using unfold::align::ClosestPoints;

namespace {
// Index and squared distance of the closest row of P to q, by exhaustive search.
std::pair<int, double> brute_force(const Eigen::MatrixXd& P, const Eigen::RowVector3d& q) {
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double d2 = (P.row(i) - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(i);
    }
  }
  return {best, best_d2};
}
}  // namespace

TEST(AlignClosestPoints, MatchesBruteForceOnRandomPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n : {1, 2, 17, 3000}) {
    Eigen::MatrixXd P(n, 3), Q(700, 3);
    for (Eigen::Index i = 0; i < P.size(); ++i) P(i) = u(rng);
    // Queries inside, around and far outside the cloud, plus a few points of the set itself.
    for (Eigen::Index i = 0; i < Q.rows(); ++i)
      for (int k = 0; k < 3; ++k) Q(i, k) = (i % 3 == 0 ? 5.0 : 1.3) * u(rng);
    for (int i = 0; i < std::min(n, 10); ++i) Q.row(i) = P.row(i);
    const ClosestPoints tree(P);
    ASSERT_EQ(tree.size(), n);
    const auto [I, D2] = tree.nearest(Q);
    ASSERT_EQ(I.size(), Q.rows());
    ASSERT_EQ(D2.size(), Q.rows());
    for (Eigen::Index i = 0; i < Q.rows(); ++i) {
      const auto [bi, bd2] = brute_force(P, Q.row(i));
      EXPECT_DOUBLE_EQ(D2[i], bd2) << "n " << n << " query " << i;
      EXPECT_EQ(I[i], bi) << "n " << n << " query " << i;  // ties have probability 0 here
      EXPECT_NEAR((P.row(I[i]) - Q.row(i)).squaredNorm(), D2[i], 1e-15);
      double single = -1.0;
      EXPECT_EQ(tree.nearest(Eigen::RowVector3d(Q.row(i)), &single), I[i]);
      EXPECT_EQ(single, D2[i]);
    }
  }
}

TEST(AlignClosestPoints, OwnsItsPointsAndHandlesEdgeCases) {
  std::srand(1);  // Eigen's Random draws from std::rand: the same points whatever ran before
  Eigen::MatrixXd P = Eigen::MatrixXd::Random(50, 3);
  const Eigen::MatrixXd copy = P;
  ClosestPoints tree(P);
  P.setZero();  // the tree keeps its own copy
  EXPECT_EQ(tree.points(), copy);
  EXPECT_EQ(tree.nearest(Eigen::RowVector3d(copy.row(13))), 13);

  ClosestPoints moved = std::move(tree);
  EXPECT_EQ(moved.nearest(Eigen::RowVector3d(copy.row(21))), 21);

  Eigen::MatrixXd Q(2, 3);
  Q << 0, 0, 0, std::numeric_limits<double>::quiet_NaN(), 0, 0;
  const auto r = moved.nearest(Q);
  EXPECT_GE(r.indices[0], 0);
  EXPECT_EQ(r.indices[1], -1);
  EXPECT_TRUE(std::isinf(r.squared_distances[1]));
  EXPECT_EQ(moved.nearest(Eigen::MatrixXd(0, 3)).indices.size(), 0);

  EXPECT_THROW(ClosestPoints(Eigen::MatrixXd(0, 3)), unfold::Error);
  EXPECT_THROW(ClosestPoints(Eigen::MatrixXd::Zero(4, 2)), unfold::Error);
  Eigen::MatrixXd bad = copy;
  bad(3, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ClosestPoints{bad}, unfold::Error);
}
