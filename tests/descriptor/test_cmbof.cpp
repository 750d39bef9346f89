// Tests of SIFT features, the visual vocabulary and the CM-BOF distance
// (src/unfold/descriptor/{sift_features,visual_vocabulary,cmbof}): determinism, serialization round
// trips and malformed bytes, exact nearest-word assignment, the view distance, clock matching, and
// invariance of the distance to rotation, scale and translation of a shape.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/descriptor/cmbof.hpp"
#include "unfold/example/articulated_shape.hpp"
#include "unfold/io/mesh_io.hpp"

using namespace unfold::descriptor;

namespace {

using unfold::testing::torus;

/// Histograms from dense per-view count vectors (66 views, `words` words).
ViewHistograms from_dense(int words, const std::vector<std::vector<int>>& dense) {
  std::vector<std::vector<int>> w(66), c(66);
  for (int v = 0; v < 66; ++v)
    for (int k = 0; k < words; ++k)
      if (dense[v][k] > 0) w[v].push_back(k), c[v].push_back(dense[v][k]);
  return ViewHistograms(words, w, c);
}

/// Random histograms: per view about `features` features over `words` words (some views empty).
ViewHistograms random_histograms(int words, int features, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::vector<int>> dense(66, std::vector<int>(words, 0));
  for (int v = 0; v < 66; ++v) {
    if (rng() % 20 == 0) continue;
    for (int f = 0; f < features; ++f) {  // skewed towards low word ids, so words repeat
      const std::uint64_t x = rng() % words, y = rng() % words;
      ++dense[v][x * y / words];
    }
  }
  return from_dense(words, dense);
}

struct Shapes {
  SiftOptions sift;
  ViewFeatures human, human_moved, ellipsoid, ring;
  VisualVocabulary vocabulary;
};

/// The features of four shapes at 128 x 128 (fast), computed once: an articulated humanoid, the
/// same rotated / scaled / translated, a bumpy ellipsoid and a torus; a 120-word vocabulary
/// trained on the three distinct shapes.
const Shapes& shapes() {
  static const Shapes s = [] {
    Shapes out;
    out.sift.image_size = 128;
    Eigen::MatrixXd V;
    Eigen::MatrixXi F;
    unfold::example::ArticulatedShapeOptions o;
    o.target_vertices = 3000;
    unfold::example::articulated_shape(o, V, F);
    out.human = cmbof_features(V, F, out.sift);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(2.1, Eigen::Vector3d(-1, 3, 2).normalized()).toRotationMatrix();
    const Eigen::MatrixXd W = ((0.37 * V * R.transpose()).rowwise() + Eigen::RowVector3d(5, 2, -3)).eval();
    out.human_moved = cmbof_features(W, F, out.sift);
    unfold::testing::unit_icosphere(4, V, F);
    V.col(0) *= 2.0;
    V.col(1) *= 1.3;
    V.col(0) += 0.15 * (5.0 * V.col(1).array()).sin().matrix();
    out.ellipsoid = cmbof_features(V, F, out.sift);
    torus(1.0, 0.35, 80, 30, V, F);
    out.ring = cmbof_features(V, F, out.sift);
    out.vocabulary = VisualVocabulary::train({&out.human, &out.ellipsoid, &out.ring}, 120, 7, 20000, 15);
    return out;
  }();
  return s;
}

}  // namespace

TEST(Sift, FeaturesPerViewAreSortedAndDeterministic) {
  const Shapes& s = shapes();
  const ViewFeatures& f = s.human;
  ASSERT_GT(f.rows(), 66 * 5);
  EXPECT_EQ(f.descriptors.rows(), f.rows());
  for (int i = 0; i < f.rows(); ++i) {
    if (i > 0) ASSERT_LE(f.view[i - 1], f.view[i]);
    ASSERT_GE(f.view[i], 0);
    ASSERT_LT(f.view[i], 66);
  }
  std::printf("SIFT features per view at 128 px: humanoid %.1f, ellipsoid %.1f, torus %.1f\n", f.rows() / 66.0,
              s.ellipsoid.rows() / 66.0, s.ring.rows() / 66.0);
  // Same input, same bytes.
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  torus(1.0, 0.35, 80, 30, V, F);
  EXPECT_EQ(to_bytes(cmbof_features(V, F, s.sift)), to_bytes(s.ring));
  // max_features_per_view caps every view.
  SiftOptions capped = s.sift;
  capped.max_features_per_view = 5;
  const ViewFeatures c = cmbof_features(V, F, capped);
  std::vector<int> per_view(66, 0);
  for (int v : c.view) ++per_view[v];
  for (int v = 0; v < 66; ++v) EXPECT_LE(per_view[v], 5);
  EXPECT_GT(c.rows(), 0);
}

TEST(Sift, OctavesAndTheExperimentalSamplingOptions) {
  // A depth image of a bumpy disc.
  DepthImage image{128, std::vector<float>(128 * 128, 0.0f)};
  int covered_grid_points = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      const double u = (x - 63.5) / 50.0, v = (y - 63.5) / 50.0;
      if (u * u + v * v >= 1.0) continue;
      image.depth[y * 128 + x] = static_cast<float>(0.5 + 0.3 * std::sqrt(1.0 - u * u - v * v) + 0.05 * std::sin(9 * u) * std::cos(7 * v));
      covered_grid_points += (x % 8 == 4 && y % 8 == 4);
    }
  SiftOptions o;
  const ViewFeatures all = sift_features({image}, o);
  ASSERT_GT(all.rows(), 5);
  ASSERT_EQ(all.octave.size(), all.view.size());
  int doubled = 0;
  for (auto k : all.octave) {
    EXPECT_GE(k, -1);
    EXPECT_LE(k, 6);
    doubled += (k == -1);
  }
  EXPECT_GT(doubled, 0);
  // Without the doubled image's octave: exactly the other keypoints.
  o.upsampled_octave = false;
  const ViewFeatures coarse = sift_features({image}, o);
  EXPECT_EQ(coarse.rows(), all.rows() - doubled);
  for (auto k : coarse.octave) EXPECT_GE(k, 0);
  // Dense sampling: one feature per grid point on the disc, at the octave of its size.
  o.upsampled_octave = true;
  o.dense_step = 8;
  o.dense_size = 24.0;
  const ViewFeatures dense = sift_features({image}, o);
  EXPECT_EQ(dense.rows(), covered_grid_points);
  for (auto k : dense.octave) EXPECT_EQ(k, 2);  // 24 / (2 x 1.6) = 2^2.9: octave 2, layer 3
  // The radii: every grid point on the disc of radius 50 lies within 180 x 50 / 64 = 141 of the
  // centre, and the outermost ones, such as (108, 84), 49.0 pixels out, at 138.
  ASSERT_EQ(dense.radius.size(), dense.view.size());
  const int outermost = *std::max_element(dense.radius.begin(), dense.radius.end());
  EXPECT_LE(outermost, 141);
  EXPECT_GE(outermost, 135);
  EXPECT_EQ(all.radius.size(), all.view.size());
  // to_bytes does not keep the octaves and radii.
  EXPECT_TRUE(view_features_from_bytes(to_bytes(all)).octave.empty());
  EXPECT_TRUE(view_features_from_bytes(to_bytes(all)).radius.empty());
}

TEST(Sift, SerializationRoundTripAndMalformedBytes) {
  const ViewFeatures& f = shapes().human;
  const std::string bytes = to_bytes(f);
  const ViewFeatures g = view_features_from_bytes(bytes);
  EXPECT_EQ(g.view, f.view);
  EXPECT_EQ(g.descriptors, f.descriptors);
  EXPECT_EQ(to_bytes(g), bytes);
  EXPECT_EQ(view_features_from_bytes(to_bytes(ViewFeatures{})).rows(), 0);
  EXPECT_THROW(view_features_from_bytes(""), unfold::Error);
  EXPECT_THROW(view_features_from_bytes(bytes.substr(0, bytes.size() - 1)), unfold::Error);
  EXPECT_THROW(view_features_from_bytes(bytes + "x"), unfold::Error);
  std::string bad = bytes;
  bad[0] = 'X';
  EXPECT_THROW(view_features_from_bytes(bad), unfold::Error);
  bad = bytes;
  bad[4] = 2;  // version
  EXPECT_THROW(view_features_from_bytes(bad), unfold::Error);
  bad = bytes;
  bad[12] = 5;  // first row's view > second row's
  bad[16] = 0;
  EXPECT_THROW(view_features_from_bytes(bad), unfold::Error);
  ViewFeatures unordered = f;
  unordered.view[0] = 3;
  EXPECT_THROW(to_bytes(unordered), unfold::Error);
}

TEST(Sift, RejectsBadInput) {
  EXPECT_THROW(sift_features({DepthImage{16, std::vector<float>(10)}}), unfold::Error);
  SiftOptions o;
  o.max_features_per_view = -1;
  EXPECT_THROW(sift_features({}, o), unfold::Error);
  EXPECT_EQ(sift_features({}).rows(), 0);
  // A blank image has no features.
  EXPECT_EQ(sift_features({DepthImage{64, std::vector<float>(64 * 64, 0.0f)}}).rows(), 0);
}

TEST(Vocabulary, TrainingIsDeterministicForASeed) {
  const Shapes& s = shapes();
  const std::vector<const ViewFeatures*> training = {&s.human, &s.ellipsoid};
  const VisualVocabulary a = VisualVocabulary::train(training, 40, 3, 3000, 5);
  const VisualVocabulary b = VisualVocabulary::train(training, 40, 3, 3000, 5);
  const VisualVocabulary c = VisualVocabulary::train(training, 40, 4, 3000, 5);
  EXPECT_EQ(a.size(), 40);
  EXPECT_EQ(to_bytes(a), to_bytes(b));
  EXPECT_NE(to_bytes(a), to_bytes(c));
  EXPECT_THROW(VisualVocabulary::train(training, s.human.rows() + s.ellipsoid.rows() + 1), unfold::Error);
  EXPECT_THROW(VisualVocabulary::train({}, 10), unfold::Error);
  EXPECT_THROW(VisualVocabulary::train({nullptr}, 10), unfold::Error);
  EXPECT_THROW(VisualVocabulary::train(training, 50, 1, 40), unfold::Error);
}

TEST(Vocabulary, AssignIsTheNearestWord) {
  const Shapes& s = shapes();
  const VisualVocabulary& voc = s.vocabulary;
  const Eigen::VectorXi word = voc.assign(s.human_moved);
  ASSERT_EQ(word.size(), s.human_moved.rows());
  for (int i = 0; i < s.human_moved.rows(); ++i) {
    const Eigen::RowVectorXd d = s.human_moved.descriptors.row(i).cast<double>();
    double best = 1e300;
    for (int w = 0; w < voc.size(); ++w) best = std::min(best, (voc.centers().row(w).cast<double>() - d).squaredNorm());
    const double got = (voc.centers().row(word(i)).cast<double>() - d).squaredNorm();
    EXPECT_LE(got, best * (1 + 1e-5) + 1e-2) << i;
  }
}

TEST(Vocabulary, AssignNearestListsTheKNearestWordsInOrder) {
  const Shapes& s = shapes();
  const VisualVocabulary& voc = s.vocabulary;
  constexpr int k = 3;
  const Eigen::MatrixXi words = voc.assign_nearest(s.human_moved, k);
  ASSERT_EQ(words.rows(), s.human_moved.rows());
  ASSERT_EQ(words.cols(), k);
  EXPECT_EQ(Eigen::VectorXi(words.col(0)), voc.assign(s.human_moved));
  for (int i = 0; i < s.human_moved.rows(); ++i) {
    const Eigen::RowVectorXd d = s.human_moved.descriptors.row(i).cast<double>();
    std::vector<double> all;
    for (int w = 0; w < voc.size(); ++w) all.push_back((voc.centers().row(w).cast<double>() - d).squaredNorm());
    std::vector<double> sorted = all;
    std::sort(sorted.begin(), sorted.end());
    for (int c = 0; c < k; ++c) {
      // The c-th listed word is (up to float rounding) the c-th nearest, and no word repeats.
      EXPECT_LE(all[words(i, c)], sorted[c] * (1 + 1e-5) + 1e-2) << i << " " << c;
      for (int e = 0; e < c; ++e) EXPECT_NE(words(i, c), words(i, e)) << i;
    }
  }
  EXPECT_THROW(voc.assign_nearest(s.human_moved, 0), unfold::Error);
  EXPECT_THROW(voc.assign_nearest(s.human_moved, voc.size() + 1), unfold::Error);
  // Counted in its k nearest words, every feature adds k to its view's total.
  const ViewHistograms h = cmbof_histograms(s.human_moved, voc, k);
  std::vector<int> per_view(66, 0);
  for (int v : s.human_moved.view) ++per_view[v];
  for (int v = 0; v < 66; ++v) EXPECT_EQ(h.total(v), k * per_view[v]);
  EXPECT_THROW(cmbof_histograms(s.human_moved, voc, 0), unfold::Error);
}

TEST(Vocabulary, SerializationRoundTripAndMalformedBytes) {
  const VisualVocabulary& voc = shapes().vocabulary;
  const std::string bytes = to_bytes(voc);
  const VisualVocabulary back = visual_vocabulary_from_bytes(bytes);
  EXPECT_EQ(back.centers(), voc.centers());
  EXPECT_EQ(back.assign(shapes().ring), voc.assign(shapes().ring));
  EXPECT_THROW(visual_vocabulary_from_bytes(bytes.substr(0, 20)), unfold::Error);
  EXPECT_THROW(visual_vocabulary_from_bytes("UFVV"), unfold::Error);
  std::string bad = bytes;
  bad[12] = 64;  // dimension
  EXPECT_THROW(visual_vocabulary_from_bytes(bad), unfold::Error);
  bad = bytes;
  bad[16] = bad[17] = '\0';
  bad[18] = static_cast<char>(0xC0);
  bad[19] = 0x7F;  // NaN
  EXPECT_THROW(visual_vocabulary_from_bytes(bad), unfold::Error);
  EXPECT_THROW(VisualVocabulary().assign(shapes().ring), unfold::Error);
}

TEST(Cmbof, ViewDistance) {
  std::vector<std::vector<int>> A(66, std::vector<int>(10, 0)), B = A;
  A[0] = {3, 1, 0, 0, 0, 0, 0, 0, 0, 2};  // 6 features
  B[0] = {1, 1, 4, 0, 0, 0, 0, 0, 0, 0};  // 6 features; intersection 1 + 1 = 2
  B[1] = {0, 2, 0, 0, 0, 0, 0, 0, 0, 0};  // A[1] empty
  A[2] = {5, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  B[2] = {2, 0, 0, 0, 0, 0, 0, 0, 0, 1};  // intersection 2, max total 5
  const ViewHistograms a = from_dense(10, A), b = from_dense(10, B);
  EXPECT_DOUBLE_EQ(cmbof_view_distance(a, 0, b, 0), 1.0 - 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(cmbof_view_distance(a, 1, b, 1), 1.0);
  EXPECT_DOUBLE_EQ(cmbof_view_distance(b, 1, a, 1), 1.0);
  EXPECT_DOUBLE_EQ(cmbof_view_distance(a, 3, b, 3), 0.0);
  EXPECT_DOUBLE_EQ(cmbof_view_distance(a, 2, b, 2), 1.0 - 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(cmbof_view_distance(a, 0, a, 0), 0.0);
  EXPECT_EQ(a.total(0), 6);
  EXPECT_THROW(cmbof_view_distance(a, 66, b, 0), unfold::Error);
  const ViewHistograms other = random_histograms(11, 5, 1);
  EXPECT_THROW(cmbof_view_distance(a, 0, other, 0), unfold::Error);
  EXPECT_THROW(cmbof_distance(a, other), unfold::Error);
  EXPECT_THROW(cmbof_distance(a, ViewHistograms{}), unfold::Error);
  // Invalid histograms.
  std::vector<std::vector<int>> w(66), c(66);
  w[0] = {3, 2};
  c[0] = {1, 1};
  EXPECT_THROW(ViewHistograms(10, w, c), unfold::Error);
  w[0] = {2, 3};
  c[0] = {1, 0};
  EXPECT_THROW(ViewHistograms(10, w, c), unfold::Error);
  EXPECT_THROW(ViewHistograms(10, std::vector<std::vector<int>>(65), std::vector<std::vector<int>>(65)), unfold::Error);
}

TEST(Cmbof, ClockMatchingFindsTheRotation) {
  // Brute force over large sparse histograms with repeated words (exercises the bit sets and the
  // excess lists), and a rotated copy matched at distance 0 by the inverse rotation.
  const ViewHistograms a = random_histograms(1500, 100, 11), b = random_histograms(1500, 100, 12);
  const auto perms = cmbof_view_permutations();
  double brute = 1e9;
  for (const auto& p : perms) {
    double sum = 0;
    for (int v = 0; v < 66; ++v) {
      // Dense reference.
      std::vector<int> ha(1500, 0), hb(1500, 0);
      for (std::size_t k = 0; k < a.words(v).size(); ++k) ha[a.words(v)[k]] = a.counts(v)[k];
      for (std::size_t k = 0; k < b.words(p[v]).size(); ++k) hb[b.words(p[v])[k]] = b.counts(p[v])[k];
      int inter = 0, sa = 0, sb = 0;
      for (int w = 0; w < 1500; ++w) inter += std::min(ha[w], hb[w]), sa += ha[w], sb += hb[w];
      sum += (sa == 0 && sb == 0) ? 0.0 : (sa == 0 || sb == 0) ? 1.0 : 1.0 - double(inter) / std::max(sa, sb);
    }
    brute = std::min(brute, sum / 66);
  }
  EXPECT_NEAR(cmbof_distance(a, b), brute, 1e-12);
  EXPECT_NEAR(cmbof_distance(b, a), brute, 1e-12);
  EXPECT_EQ(cmbof_distance(a, a), 0.0);
  // b_rot view p[v] = a view v, so matching a against b_rot needs rotation p.
  const int k = 17;
  std::vector<std::vector<int>> w(66), c(66);
  for (int v = 0; v < 66; ++v) {
    w[perms[k][v]].assign(a.words(v).begin(), a.words(v).end());
    c[perms[k][v]].assign(a.counts(v).begin(), a.counts(v).end());
  }
  const ViewHistograms rotated(1500, w, c);
  const CmbofMatch m = cmbof_match(a, rotated);
  EXPECT_EQ(m.distance, 0.0);
  EXPECT_EQ(m.rotation, k);
}

TEST(Cmbof, WeightedClockMatchingAgainstBruteForce) {
  const ViewHistograms a = random_histograms(300, 40, 31), b = random_histograms(300, 40, 32);
  // All weights 1: exactly the unweighted distance.
  const WordWeights ones(300, 1.0);
  EXPECT_NEAR(cmbof_distance(a, b, ones), cmbof_distance(a, b), 1e-12);
  EXPECT_EQ(cmbof_match(a, b, ones).rotation, cmbof_match(a, b).rotation);
  // Random weights against a dense reference.
  std::mt19937 rng(33);
  WordWeights g(300);
  for (double& w : g) w = std::uniform_real_distribution<double>(0.0, 3.0)(rng);
  const auto perms = cmbof_view_permutations();
  double brute = 1e9;
  for (const auto& p : perms) {
    double sum = 0;
    for (int v = 0; v < 66; ++v) {
      std::vector<double> ha(300, 0), hb(300, 0);
      for (std::size_t k = 0; k < a.words(v).size(); ++k) ha[a.words(v)[k]] = a.counts(v)[k];
      for (std::size_t k = 0; k < b.words(p[v]).size(); ++k) hb[b.words(p[v])[k]] = b.counts(p[v])[k];
      double inter = 0, sa = 0, sb = 0;
      for (int w = 0; w < 300; ++w) inter += g[w] * std::min(ha[w], hb[w]), sa += g[w] * ha[w], sb += g[w] * hb[w];
      const double d = (sa == 0 && sb == 0) ? 0.0 : (sa == 0 || sb == 0) ? 1.0 : 1.0 - inter / std::max(sa, sb);
      if (v == 5 && &p == &perms[3]) EXPECT_NEAR(cmbof_view_distance(a, 5, b, p[5], g), d, 1e-12);
      sum += d;
    }
    brute = std::min(brute, sum / 66);
  }
  EXPECT_NEAR(cmbof_distance(a, b, g), brute, 1e-12);
  EXPECT_NEAR(cmbof_distance(b, a, g), brute, 1e-12);
  EXPECT_EQ(cmbof_distance(a, a, g), 0.0);
  // Clock matching's table walk gives each view pair's distance to the bit (same terms, same
  // order as the per-pair merge of cmbof_view_distance), so the best mean is the same double:
  // on many pairs, with words of weight 0, empty views and two vocabulary sizes on one thread.
  auto best_of_merges = [&perms](const ViewHistograms& x, const ViewHistograms& y, const WordWeights& w) {
    double exact = 1e9;
    for (const auto& p : perms) {
      double sum = 0.0;
      for (int v = 0; v < 66; ++v) sum += cmbof_view_distance(x, v, y, p[v], w);
      exact = std::min(exact, sum / 66.0);
    }
    return exact;
  };
  for (int words : {300, 17}) {
    WordWeights w(words);
    for (int k = 0; k < words; ++k) w[k] = k % 5 == 0 ? 0.0 : std::uniform_real_distribution<double>(0.0, 3.0)(rng);
    for (unsigned seed = 40; seed < 46; ++seed) {
      ViewHistograms x = random_histograms(words, 40, seed), y = random_histograms(words, 40, seed + 100);
      if (seed == 41) {  // some empty views
        std::vector<std::vector<int>> wx(66), cx(66);
        for (int v = 0; v < 66; ++v)
          if (v % 3 != 0) {
            wx[v].assign(x.words(v).begin(), x.words(v).end());
            cx[v].assign(x.counts(v).begin(), x.counts(v).end());
          }
        x = ViewHistograms(words, wx, cx);
      }
      EXPECT_EQ(cmbof_distance(x, y, w), best_of_merges(x, y, w)) << words << " words, seed " << seed;
    }
  }
  EXPECT_THROW(cmbof_distance(a, b, WordWeights(299, 1.0)), unfold::Error);
  g[7] = -1.0;
  EXPECT_THROW(cmbof_distance(a, b, g), unfold::Error);
  g[7] = std::nan("");
  EXPECT_THROW(cmbof_match(a, b, g), unfold::Error);
}

TEST(Cmbof, InverseViewFrequencyCountsTheViewsHoldingEachWord) {
  // Word 0 in every view of both shapes, word 1 in one view of one, word 2 in none.
  std::vector<std::vector<int>> w(66, std::vector<int>{0}), c(66, std::vector<int>{3});
  const ViewHistograms plain(3, w, c);
  w[10] = {0, 1};
  c[10] = {1, 2};
  const ViewHistograms with_rare(3, w, c);
  const WordWeights g = inverse_view_frequency({&plain, &with_rare});
  ASSERT_EQ(g.size(), 3u);
  EXPECT_NEAR(g[0], 0.0, 1e-15);
  EXPECT_NEAR(g[1], std::log(132.0), 1e-12);
  EXPECT_NEAR(g[2], std::log(132.0), 1e-12);  // held by no view: counted as 1
  EXPECT_THROW(inverse_view_frequency({}), unfold::Error);
  const ViewHistograms other = random_histograms(4, 5, 1);
  EXPECT_THROW(inverse_view_frequency({&plain, &other}), unfold::Error);
  // A word in every view weighs 0: two shapes that differ only in how often they hold it match.
  std::vector<std::vector<int>> c2(66, std::vector<int>{9});
  const ViewHistograms more_of_word_0(3, std::vector<std::vector<int>>(66, std::vector<int>{0}), c2);
  EXPECT_NEAR(cmbof_distance(plain, more_of_word_0), 1.0 - 3.0 / 9.0, 1e-12);
  EXPECT_EQ(cmbof_distance(plain, more_of_word_0, g), 0.0);
}

TEST(Cmbof, HistogramsSerializationRoundTripAndMalformedBytes) {
  const Shapes& s = shapes();
  const ViewHistograms h = cmbof_histograms(s.human, s.vocabulary);
  EXPECT_EQ(h.views(), 66);
  EXPECT_EQ(h.vocabulary_size(), s.vocabulary.size());
  std::vector<int> per_view(66, 0);
  for (int v : s.human.view) ++per_view[v];
  for (int v = 0; v < 66; ++v) EXPECT_EQ(h.total(v), per_view[v]);
  const std::string bytes = to_bytes(h);
  const ViewHistograms back = view_histograms_from_bytes(bytes);
  EXPECT_EQ(to_bytes(back), bytes);
  EXPECT_EQ(cmbof_distance(back, h), 0.0);
  EXPECT_THROW(view_histograms_from_bytes(bytes.substr(0, bytes.size() - 4)), unfold::Error);
  EXPECT_THROW(view_histograms_from_bytes("UFVH"), unfold::Error);
  std::string bad = bytes;
  bad[12] = 65;  // views
  EXPECT_THROW(view_histograms_from_bytes(bad), unfold::Error);
  // An entry's word beyond the vocabulary.
  bad = bytes;
  const std::size_t first_entry = 16 + 4 * 66;
  ASSERT_GT(bytes.size(), first_entry + 8);
  bad[first_entry + 3] = 0x7F;
  EXPECT_THROW(view_histograms_from_bytes(bad), unfold::Error);
  ViewFeatures wrong_view = s.ring;
  wrong_view.view.back() = 66;
  EXPECT_THROW(cmbof_histograms(wrong_view, s.vocabulary), unfold::Error);
}

TEST(Cmbof, DistanceIsInvariantToRotationScaleAndTranslation) {
  const Shapes& s = shapes();
  const ViewHistograms human = cmbof_histograms(s.human, s.vocabulary);
  const ViewHistograms moved = cmbof_histograms(s.human_moved, s.vocabulary);
  const ViewHistograms ellipsoid = cmbof_histograms(s.ellipsoid, s.vocabulary);
  const ViewHistograms ring = cmbof_histograms(s.ring, s.vocabulary);
  const double same = cmbof_distance(human, moved);
  const double to_ellipsoid = cmbof_distance(human, ellipsoid), to_ring = cmbof_distance(human, ring);
  std::printf("CM-BOF distances: moved copy %.3f, ellipsoid %.3f, torus %.3f, ellipsoid-torus %.3f\n", same,
              to_ellipsoid, to_ring, cmbof_distance(ellipsoid, ring));
  // The cameras follow the octahedral rotations, so the moved copy's images are its images
  // permuted and turned by quarter turns: nearly the same SIFT features (measured 0.009).
  EXPECT_LT(same, 0.03);
  EXPECT_LT(same, 0.2 * std::min(to_ellipsoid, to_ring));
}

TEST(Cmbof, DistanceIsFast) {
  const ViewHistograms a = random_histograms(1500, 100, 21), b = random_histograms(1500, 100, 22);
  // The fastest of 10 batches: a batch the scheduler preempts on a busy machine says nothing
  // about the kernel's speed (one 2000-distance loop failed the bound beside a parallel build).
  const int batches = 10, reps = 200;
  double sink = 0, us = std::numeric_limits<double>::infinity();
  for (int k = 0; k < batches; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) sink += cmbof_distance(a, b);
    us = std::min(us, 1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps);
  }
  std::printf("cmbof_distance (1500 words, ~100 features per view): %.1f us (sum %.3f)\n", us, sink);
  EXPECT_LT(us, 200.0);  // 93-96 us on this project's 2-core machine (session 24)
}

// Timing on a benchmark mesh (not run by default: --gtest_also_run_disabled_tests).
TEST(Cmbof, DISABLED_TimingOnBenchmarkMesh) {
  const std::string dir = unfold::testing::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "no shared data";
  std::filesystem::path path;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(dir) / "mcgill_articulated")) {
    path = e.path();
    break;
  }
  const auto mesh = unfold::io::read_surface(path);
  auto t0 = std::chrono::steady_clock::now();
  const ViewFeatures f = cmbof_features(mesh.V, mesh.F);
  const double features_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t0 = std::chrono::steady_clock::now();
  const auto images = render_depth_images(normalize_pose(mesh.V, mesh.F), mesh.F, cmbof_viewpoints(), 256);
  const double render_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  VisualVocabulary::Centers C = VisualVocabulary::Centers::Random(1500, 128).array().abs() * 100.0f;
  const VisualVocabulary voc(C);
  t0 = std::chrono::steady_clock::now();
  const Eigen::VectorXi words = voc.assign(f);
  const double assign_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %lld triangles; cmbof_features %.3f s (render %.3f s), %.1f features per view, assign to 1500 "
              "words %.4f s\n",
              path.filename().c_str(), static_cast<long long>(mesh.F.rows()), features_s, render_s, f.rows() / 66.0,
              assign_s);
}
