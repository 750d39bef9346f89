// GCC 12 reports a false -Waggressive-loop-optimizations inside Eigen's matrix-vector kernel
// (instantiated by the distance product below); the code is fine.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Waggressive-loop-optimizations"
#endif
#include "unfold/descriptor/visual_vocabulary.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <utility>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/descriptor/byte_format.hpp"
#include "unfold/descriptor/kmeans.hpp"

namespace unfold::descriptor {
namespace {

const std::string kContext = "visual vocabulary";
constexpr char kMagic[4] = {'U', 'F', 'V', 'V'};
constexpr std::uint32_t kVersion = 1;

using detail::get_u32;
using detail::put_u32;

/// Uniform integer in [0, n) from a 64-bit generator, without modulo bias.
std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
  std::uint64_t x;
  do x = rng();
  while (x >= limit);
  return x % n;
}

}  // namespace

VisualVocabulary::VisualVocabulary(Centers centers) : centers_(std::move(centers)) {
  if (centers_.rows() < 1) throw Error(kContext, "a vocabulary needs at least one word");
  if (!centers_.allFinite()) throw Error(kContext, "word centres must be finite");
  squared_norms_ = centers_.rowwise().squaredNorm();
}

VisualVocabulary VisualVocabulary::train(const std::vector<const ViewFeatures*>& shapes, int words,
                                         std::uint64_t seed, int max_training_descriptors, int max_iterations) {
  if (words < 1) throw Error(kContext, "the number of words must be >= 1");
  if (max_training_descriptors < 1) throw Error(kContext, "max_training_descriptors must be >= 1");
  if (max_iterations < 1) throw Error(kContext, "max_iterations must be >= 1");
  // Every descriptor as (shape, row).
  std::vector<std::pair<int, int>> all;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    if (shapes[s] == nullptr) throw Error(kContext, "training shape " + std::to_string(s) + " is null");
    for (Eigen::Index r = 0; r < shapes[s]->descriptors.rows(); ++r) all.push_back({static_cast<int>(s), static_cast<int>(r)});
  }
  if (all.size() < static_cast<std::size_t>(words))
    throw Error(kContext, "only " + std::to_string(all.size()) + " training descriptors for " + std::to_string(words) +
                              " words (train on more shapes, or ask for fewer words)");
  // Seeded subsample: a partial Fisher-Yates shuffle, then back into input order.
  std::mt19937_64 rng(seed);
  const std::size_t m = std::min<std::size_t>(all.size(), static_cast<std::size_t>(max_training_descriptors));
  if (m < static_cast<std::size_t>(words))
    throw Error(kContext, "max_training_descriptors (" + std::to_string(m) + ") is below the number of words");
  if (m < all.size()) {
    for (std::size_t i = 0; i < m; ++i) std::swap(all[i], all[i + uniform_below(rng, all.size() - i)]);
    all.resize(m);
    std::sort(all.begin(), all.end());
  }
  RowMatrixXf data(static_cast<Eigen::Index>(m), 128);
  for (std::size_t i = 0; i < m; ++i)
    data.row(static_cast<Eigen::Index>(i)) = shapes[all[i].first]->descriptors.row(all[i].second).cast<float>();
  return VisualVocabulary(kmeans_centers(data, words, rng(), max_iterations, 1.0, kContext));
}

Eigen::VectorXi VisualVocabulary::assign(const ViewFeatures& features) const {
  return assign_nearest(features, 1).col(0);
}

Eigen::MatrixXi VisualVocabulary::assign_nearest(const ViewFeatures& features, int k) const {
  if (size() == 0) throw Error(kContext, "the vocabulary is empty");
  if (k < 1 || k > size()) throw Error(kContext, "k must be in 1.." + std::to_string(size()));
  const Eigen::Index n = features.descriptors.rows();
  Eigen::MatrixXi out(n, k);
  constexpr Eigen::Index kBlock = 128;
  const Eigen::Index blocks = (n + kBlock - 1) / kBlock;
  tbb::parallel_for(Eigen::Index{0}, blocks, [&](Eigen::Index b) {
    const Eigen::Index r0 = b * kBlock, rows = std::min(kBlock, n - r0);
    const Eigen::Matrix<float, Eigen::Dynamic, 128, Eigen::RowMajor> D =
        features.descriptors.middleRows(r0, rows).cast<float>();
    // ||d - c||^2 = ||d||^2 - 2 d.c + ||c||^2; ||d||^2 does not change the argmin.
    const Eigen::MatrixXf G = centers_ * D.transpose();  // words x rows: column j = d_j . c_w
    // The k best (value, word) pairs in increasing order; insertion keeps ties to the lower word.
    std::vector<std::pair<float, int>> best(static_cast<std::size_t>(k));
    for (Eigen::Index j = 0; j < rows; ++j) {
      int kept = 0;
      for (Eigen::Index w = 0; w < G.rows(); ++w) {
        const float value = squared_norms_(w) - 2.0f * G(w, j);
        if (kept == k && !(value < best[k - 1].first)) continue;
        int p = kept < k ? kept++ : k - 1;
        while (p > 0 && value < best[p - 1].first) best[p] = best[p - 1], --p;
        best[p] = {value, static_cast<int>(w)};
      }
      for (int c = 0; c < k; ++c) out(r0 + j, c) = best[c].second;
    }
  });
  return out;
}

std::string to_bytes(const VisualVocabulary& vocabulary) {
  const auto& C = vocabulary.centers();
  std::string s = detail::blob_header(kMagic, kVersion);
  put_u32(s, static_cast<std::uint32_t>(C.rows()));
  put_u32(s, 128);
  s.reserve(16 + C.size() * 4);
  for (Eigen::Index i = 0; i < C.size(); ++i) detail::put_f32(s, C.data()[i]);
  return s;
}

VisualVocabulary visual_vocabulary_from_bytes(std::string_view bytes) {
  detail::check_blob_header(bytes, 16, kMagic, kVersion, kContext, "vocabulary");
  const std::uint64_t words = get_u32(bytes, 8);
  if (get_u32(bytes, 12) != 128) throw Error(kContext, "descriptor dimension is not 128");
  if (words < 1) throw Error(kContext, "no words");
  detail::check_blob_size(bytes, 16 + words * 128 * 4, words, "words", kContext);
  VisualVocabulary::Centers C(static_cast<Eigen::Index>(words), 128);
  for (Eigen::Index i = 0; i < C.size(); ++i) C.data()[i] = detail::get_f32(bytes, 16 + 4 * static_cast<std::size_t>(i));
  if (!C.allFinite()) throw Error(kContext, "non-finite word centre");
  return VisualVocabulary(std::move(C));
}

}  // namespace unfold::descriptor
