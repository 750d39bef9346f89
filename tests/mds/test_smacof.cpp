#include <gtest/gtest.h>

#include "mds/mds_test_util.hpp"
#include "unfold/common/error.hpp"
#include "unfold/mds/classical_mds.hpp"
#include "unfold/mds/smacof.hpp"

using namespace unfold::mds;
using namespace unfold::mds_test;

namespace {

Eigen::MatrixXd noisy(const Eigen::MatrixXd& P, double amount, unsigned seed) {
  return P + amount * (random_points(static_cast<int>(P.rows()), static_cast<int>(P.cols()), seed).array() - 0.5).matrix();
}

void expect_monotone(const std::vector<double>& s) {
  ASSERT_GE(s.size(), 2u);
  for (size_t i = 1; i < s.size(); ++i) EXPECT_LE(s[i], s[i - 1] * (1 + 1e-12) + 1e-300) << "step " << i;
}

}  // namespace

TEST(MdsSmacof, StressDecreasesMonotonicallyToZeroForEuclideanInput) {
  const Eigen::MatrixXd P = random_points(80, 3, 21);
  const Eigen::MatrixXd D = euclidean_distances(P, P);
  SmacofOptions o;
  o.max_iterations = 3000;
  o.tolerance = 1e-14;
  const SmacofResult r = smacof(D, noisy(P, 0.6, 4), o);
  expect_monotone(r.stress);
  EXPECT_EQ(r.iterations + 1, static_cast<int>(r.stress.size()));
  EXPECT_GT(r.stress.front(), 1.0);
  const double eta2 = 0.5 * D.squaredNorm();
  EXPECT_LT(r.stress.back() / eta2, 1e-12);
  EXPECT_NEAR(r.stress.back(), stress(D, r.X), 1e-12 * eta2);
  EXPECT_LT(procrustes_rms(P, r.X), 1e-5);
  EXPECT_LT(r.X.colwise().mean().norm(), 1e-12);
}

TEST(MdsSmacof, WeightedStressDecreasesMonotonicallyToZero) {
  const Eigen::MatrixXd P = random_points(50, 3, 8);
  const Eigen::MatrixXd D = euclidean_distances(P, P);
  SmacofOptions o;
  o.max_iterations = 3000;
  o.tolerance = 1e-14;
  o.weights = 0.5 + random_points(50, 50, 9).array();
  // Unsymmetric weights are symmetrized; zero weights drop entries (a few, keeping the graph connected).
  o.weights(3, 7) = o.weights(7, 3) = 0;
  Eigen::MatrixXd Dbad = D;
  Dbad(3, 7) = Dbad(7, 3) = std::numeric_limits<double>::quiet_NaN();
  const SmacofResult r = smacof(Dbad, noisy(P, 0.6, 10), o);
  expect_monotone(r.stress);
  EXPECT_LT(r.stress.back() / (0.5 * D.squaredNorm()), 1e-12);
  EXPECT_LT(procrustes_rms(P, r.X), 1e-5);
}

TEST(MdsSmacof, UnitWeightsMatchUnweightedAndDefaultStartIsClassical) {
  // Non-Euclidean dissimilarities (distances along a bent curve), where SMACOF has work to do.
  const int k = 40;
  Eigen::MatrixXd D(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) D(i, j) = std::abs(i - j) + 0.3 * std::sqrt(std::abs(i - j));
  SmacofOptions o;
  o.max_iterations = 50;
  o.tolerance = 0;
  const SmacofResult a = smacof(D, Eigen::MatrixXd(), o);
  const SmacofResult b = smacof(D, classical_mds(D, 3), o);
  o.weights = Eigen::MatrixXd::Ones(k, k);
  const SmacofResult c = smacof(D, classical_mds(D, 3), o);
  EXPECT_EQ(a.iterations, 50);
  EXPECT_FALSE(a.converged);
  EXPECT_LT((a.X - b.X).norm(), 1e-12);
  EXPECT_LT((b.X - c.X).norm(), 1e-8 * b.X.norm());
  expect_monotone(a.stress);
  EXPECT_LT(a.stress.back(), 0.9 * a.stress.front());  // improves on classical MDS
  EXPECT_NEAR(a.stress.front(), stress(D, classical_mds(D, 3)), 1e-9 * a.stress.front());
}

TEST(MdsSmacof, StopsOnRelativeStressChange) {
  const int k = 30;
  Eigen::MatrixXd D(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) D(i, j) = std::sqrt(std::abs(i - j));
  SmacofOptions o;
  o.tolerance = 1e-3;
  const SmacofResult r = smacof(D, Eigen::MatrixXd(), o);
  ASSERT_TRUE(r.converged);
  ASSERT_GE(r.stress.size(), 2u);
  const size_t h = r.stress.size();
  EXPECT_LE(r.stress[h - 2] - r.stress[h - 1], 1e-3 * r.stress[h - 2]);
  for (size_t i = 1; i + 1 < h; ++i) EXPECT_GT(r.stress[i - 1] - r.stress[i], 1e-3 * r.stress[i - 1]);
}

TEST(MdsSmacof, OutOfSamplePlacementIsExactForEuclideanInputAndNeverWorse) {
  const Eigen::MatrixXd P = random_points(200, 3, 12);
  const Eigen::MatrixXd L = random_points(15, 3, 13);  // landmarks, fixed
  const Eigen::MatrixXd DL = euclidean_distances(L, P);
  const Eigen::MatrixXd start = noisy(P, 0.2, 14);
  const Eigen::MatrixXd X = smacof_out_of_sample(L, DL, start, 1000, 1e-15);
  EXPECT_LT((X - P).cwiseAbs().maxCoeff(), 1e-6);
  // Non-Euclidean distances: every point's own stress goes down (or stays).
  const Eigen::MatrixXd Dn = DL + 0.1 * random_points(15, 200, 15);
  const Eigen::MatrixXd Xn = smacof_out_of_sample(L, Dn, start, 50, 0);
  auto point_stress = [&](const Eigen::MatrixXd& Z, int a) {
    return (euclidean_distances(L, Z.row(a)) - Dn.col(a)).squaredNorm();
  };
  for (int a = 0; a < 200; ++a) EXPECT_LE(point_stress(Xn, a), point_stress(start, a) * (1 + 1e-12));
  EXPECT_EQ(smacof_out_of_sample(L, Dn, start, 0, 0), start);
  EXPECT_THROW(smacof_out_of_sample(L, Dn, start.topRows(5)), unfold::Error);
}

TEST(MdsSmacof, RejectsBadInput) {
  const Eigen::MatrixXd D = euclidean_distances(random_points(6, 3, 1), random_points(6, 3, 1));
  EXPECT_THROW(smacof(Eigen::MatrixXd::Zero(3, 4), Eigen::MatrixXd()), unfold::Error);
  EXPECT_THROW(smacof(D, Eigen::MatrixXd::Zero(5, 3)), unfold::Error);
  SmacofOptions o;
  o.weights = Eigen::MatrixXd::Zero(6, 6);  // connects nothing
  EXPECT_THROW(smacof(D, Eigen::MatrixXd(), o), unfold::Error);
  o.weights = Eigen::MatrixXd::Ones(5, 5);
  EXPECT_THROW(smacof(D, Eigen::MatrixXd(), o), unfold::Error);
  Eigen::MatrixXd Dn = D;
  Dn(0, 1) = Dn(1, 0) = -1;
  EXPECT_THROW(smacof(Dn, Eigen::MatrixXd()), unfold::Error);
}
