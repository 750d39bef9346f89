#include "unfold/descriptor/cmbof.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <map>
#include <utility>

#include "unfold/common/error.hpp"
#include "unfold/descriptor/byte_format.hpp"

namespace unfold::descriptor {
namespace {

const std::string kHistContext = "view histograms";
const std::string kDistContext = "cmbof distance";
constexpr char kMagic[4] = {'U', 'F', 'V', 'H'};
constexpr std::uint32_t kVersion = 1;

using detail::get_u32;
using detail::put_u32;

/// The distinct (view of a, view of b) pairs that clock matching compares, and per rotation the
/// 66 pair indices it sums (in view order).
struct PairTable {
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::array<int, 66>> pair_of;  // [rotation][v]
  std::array<std::vector<int>, 66> pairs_with_a;  // [view of a]: the indices of its pairs
};

const PairTable& pair_table() {
  static const PairTable table = [] {
    PairTable t;
    std::map<std::pair<int, int>, int> index;
    for (const auto& perm : cmbof_view_permutations()) {
      std::array<int, 66> row{};
      for (int v = 0; v < 66; ++v) {
        const auto key = std::make_pair(v, perm[v]);
        auto [it, inserted] = index.emplace(key, static_cast<int>(t.pairs.size()));
        if (inserted) t.pairs.push_back(key);
        row[v] = it->second;
      }
      t.pair_of.push_back(row);
    }
    for (std::size_t p = 0; p < t.pairs.size(); ++p) t.pairs_with_a[t.pairs[p].first].push_back(static_cast<int>(p));
    return t;
  }();
  return table;
}

using PairDistances = std::array<double, 66 * 66>;  // indexed like PairTable::pairs (the rest unused)

/// Clock matching's last step: the rotation whose 66 view pairs have the smallest mean distance.
CmbofMatch best_rotation(const PairTable& t, const PairDistances& d) {
  CmbofMatch best{2.0, 0};
  for (std::size_t r = 0; r < t.pair_of.size(); ++r) {
    double sum = 0.0;
    for (int v = 0; v < 66; ++v) sum += d[t.pair_of[r][v]];
    const double mean = sum / 66.0;
    if (mean < best.distance) best = {mean, static_cast<int>(r)};
  }
  return best;
}

}  // namespace

/// The view-distance kernel, with access to the bit sets. Built twice: with the POPCNT
/// instruction where the CPU has it, and portable.
struct CmbofKernel {
  [[gnu::always_inline]] static inline double view_distance(const ViewHistograms& a, int va, const ViewHistograms& b,
                                                              int vb) {
    const int sa = a.total_[va], sb = b.total_[vb];
    if (sa == 0 || sb == 0) return (sa == 0 && sb == 0) ? 0.0 : 1.0;
    const std::uint64_t* x = a.bits_.data() + static_cast<std::size_t>(va) * a.blocks_;
    const std::uint64_t* y = b.bits_.data() + static_cast<std::size_t>(vb) * b.blocks_;
    int common = 0;
    for (int k = 0; k < a.blocks_; ++k) common += std::popcount(x[k] & y[k]);
    // sum_w min(h_a, h_b) = #{w: both >= 1} + sum_w min(h_a - 1, h_b - 1) over words with both >= 2.
    int i = a.excess_offsets_[va], i_end = a.excess_offsets_[va + 1];
    int j = b.excess_offsets_[vb], j_end = b.excess_offsets_[vb + 1];
    while (i < i_end && j < j_end) {
      const int wa = a.excess_word_[i], wb = b.excess_word_[j];
      if (wa == wb) {
        common += std::min(a.excess_count_[i], b.excess_count_[j]);
        ++i, ++j;
      } else if (wa < wb) {
        ++i;
      } else {
        ++j;
      }
    }
    return 1.0 - static_cast<double>(common) / static_cast<double>(std::max(sa, sb));
  }

  [[gnu::always_inline]] static inline CmbofMatch match_body(const ViewHistograms& a, const ViewHistograms& b) {
    const PairTable& t = pair_table();
    PairDistances d;
    for (std::size_t p = 0; p < t.pairs.size(); ++p) d[p] = view_distance(a, t.pairs[p].first, b, t.pairs[p].second);
    return best_rotation(t, d);
  }

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  __attribute__((target("popcnt"))) static CmbofMatch match_popcnt(const ViewHistograms& a, const ViewHistograms& b) {
    return match_body(a, b);
  }
  static bool has_popcnt() {
    static const bool has = __builtin_cpu_supports("popcnt");
    return has;
  }
#endif
  static CmbofMatch match_portable(const ViewHistograms& a, const ViewHistograms& b) { return match_body(a, b); }

  static CmbofMatch match(const ViewHistograms& a, const ViewHistograms& b) {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
    if (has_popcnt()) return match_popcnt(a, b);
#endif
    return match_portable(a, b);
  }
};

ViewHistograms::ViewHistograms(int vocabulary_size, const std::vector<std::vector<int>>& words,
                               const std::vector<std::vector<int>>& counts)
    : vocabulary_size_(vocabulary_size) {
  if (vocabulary_size < 1) throw Error(kHistContext, "the vocabulary size must be >= 1");
  if (words.size() != kCmbofViews || counts.size() != kCmbofViews)
    throw Error(kHistContext, "expected 66 views, got " + std::to_string(words.size()));
  blocks_ = (vocabulary_size + 63) / 64;
  bits_.assign(static_cast<std::size_t>(kCmbofViews) * blocks_, 0);
  offsets_.push_back(0);
  excess_offsets_.push_back(0);
  for (int v = 0; v < kCmbofViews; ++v) {
    if (words[v].size() != counts[v].size())
      throw Error(kHistContext, "view " + std::to_string(v) + ": words and counts differ in length");
    int total = 0;
    for (std::size_t k = 0; k < words[v].size(); ++k) {
      const int w = words[v][k], c = counts[v][k];
      if (w < 0 || w >= vocabulary_size || (k > 0 && w <= words[v][k - 1]))
        throw Error(kHistContext, "view " + std::to_string(v) + ": word ids must be increasing in 0.." +
                                      std::to_string(vocabulary_size - 1));
      if (c < 1 || c > (1 << 24)) throw Error(kHistContext, "view " + std::to_string(v) + ": counts must be 1..2^24");
      word_.push_back(w);
      count_.push_back(c);
      total += c;
      if (total > (1 << 24)) throw Error(kHistContext, "view " + std::to_string(v) + ": more than 2^24 features");
      bits_[static_cast<std::size_t>(v) * blocks_ + w / 64] |= std::uint64_t{1} << (w % 64);
      if (c >= 2) {
        excess_word_.push_back(w);
        excess_count_.push_back(c - 1);
      }
    }
    total_.push_back(total);
    offsets_.push_back(static_cast<int>(word_.size()));
    excess_offsets_.push_back(static_cast<int>(excess_word_.size()));
  }
}

ViewHistograms cmbof_histograms(const ViewFeatures& features, const VisualVocabulary& vocabulary,
                                int words_per_feature) {
  const std::string c = "cmbof_histograms";
  if (vocabulary.size() == 0) throw Error(c, "the vocabulary is empty");
  if (static_cast<std::size_t>(features.descriptors.rows()) != features.view.size())
    throw Error(c, "descriptors and view have different numbers of rows");
  for (int v : features.view)
    if (v < 0 || v >= kCmbofViews) throw Error(c, "view id " + std::to_string(v) + " outside 0..65");
  if (words_per_feature < 1 || words_per_feature > vocabulary.size())
    throw Error(c, "words per feature must be in 1.." + std::to_string(vocabulary.size()));
  const Eigen::MatrixXi word = vocabulary.assign_nearest(features, words_per_feature);
  std::vector<std::vector<int>> per_view(kCmbofViews);
  for (std::size_t i = 0; i < features.view.size(); ++i)
    for (int k = 0; k < words_per_feature; ++k)
      per_view[features.view[i]].push_back(word(static_cast<Eigen::Index>(i), k));
  std::vector<std::vector<int>> words(kCmbofViews), counts(kCmbofViews);
  for (int v = 0; v < kCmbofViews; ++v) {
    std::vector<int>& ids = per_view[v];
    std::sort(ids.begin(), ids.end());
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (k > 0 && ids[k] == ids[k - 1]) {
        ++counts[v].back();
      } else {
        words[v].push_back(ids[k]);
        counts[v].push_back(1);
      }
    }
  }
  return ViewHistograms(vocabulary.size(), words, counts);
}

ViewHistograms cmbof_descriptor(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                const VisualVocabulary& vocabulary, const SiftOptions& options) {
  if (vocabulary.size() == 0) throw Error("cmbof_descriptor", "the vocabulary is empty");
  return cmbof_histograms(cmbof_features(V, F, options), vocabulary);
}

namespace {

/// What every distance needs of its two histogram sets: both built, on one vocabulary.
void check_comparable(const ViewHistograms& a, const ViewHistograms& b) {
  if (a.views() != kCmbofViews || b.views() != kCmbofViews) throw Error(kDistContext, "histograms are not built");
  if (a.vocabulary_size() != b.vocabulary_size())
    throw Error(kDistContext, "vocabulary sizes differ (" + std::to_string(a.vocabulary_size()) + " and " +
                                  std::to_string(b.vocabulary_size()) + ")");
}

void check_views(int view_a, int view_b) {
  if (view_a < 0 || view_a >= kCmbofViews || view_b < 0 || view_b >= kCmbofViews)
    throw Error(kDistContext, "view index outside 0..65");
}

}  // namespace

double cmbof_view_distance(const ViewHistograms& a, int view_a, const ViewHistograms& b, int view_b) {
  check_comparable(a, b);
  check_views(view_a, view_b);
  return CmbofKernel::view_distance(a, view_a, b, view_b);
}

CmbofMatch cmbof_match(const ViewHistograms& a, const ViewHistograms& b) {
  check_comparable(a, b);
  return CmbofKernel::match(a, b);
}

double cmbof_distance(const ViewHistograms& a, const ViewHistograms& b) { return cmbof_match(a, b).distance; }

namespace {

void check_pair(const ViewHistograms& a, const ViewHistograms& b, const WordWeights& g) {
  check_comparable(a, b);
  if (static_cast<int>(g.size()) != a.vocabulary_size())
    throw Error(kDistContext, std::to_string(g.size()) + " word weights for a vocabulary of " +
                                  std::to_string(a.vocabulary_size()) + " words");
  for (double w : g)
    if (!(w >= 0.0) || !std::isfinite(w)) throw Error(kDistContext, "word weights must be finite and >= 0");
}

double weighted_mass(const ViewHistograms& h, int v, const WordWeights& g) {
  double m = 0.0;
  const auto words = h.words(v), counts = h.counts(v);
  for (std::size_t k = 0; k < words.size(); ++k) m += g[words[k]] * counts[k];
  return m;
}

double weighted_distance_from_common(double common, double mass_a, double mass_b) {
  const double larger = std::max(mass_a, mass_b);
  if (!(larger > 0.0)) return 0.0;  // both empty (or only weight-0 words)
  return std::clamp(1.0 - common / larger, 0.0, 1.0);
}

double weighted_view_distance(const ViewHistograms& a, int va, double mass_a, const ViewHistograms& b, int vb,
                              double mass_b, const WordWeights& g) {
  const auto wa = a.words(va), ca = a.counts(va), wb = b.words(vb), cb = b.counts(vb);
  double common = 0.0;
  for (std::size_t i = 0, j = 0; i < wa.size() && j < wb.size();) {
    if (wa[i] == wb[j]) {
      common += g[wa[i]] * std::min(ca[i], cb[j]);
      ++i, ++j;
    } else if (wa[i] < wb[j]) {
      ++i;
    } else {
      ++j;
    }
  }
  return weighted_distance_from_common(common, mass_a, mass_b);
}

}  // namespace

WordWeights inverse_view_frequency(const std::vector<const ViewHistograms*>& shapes) {
  if (shapes.empty()) throw Error(kDistContext, "inverse view frequency of no shapes");
  const int words = shapes.front()->vocabulary_size();
  std::vector<std::int64_t> holding(static_cast<std::size_t>(words), 0);
  for (const ViewHistograms* h : shapes) {
    if (h->views() != kCmbofViews) throw Error(kDistContext, "histograms are not built");
    if (h->vocabulary_size() != words) throw Error(kDistContext, "vocabulary sizes differ");
    for (int v = 0; v < kCmbofViews; ++v)
      for (int w : h->words(v)) ++holding[w];
  }
  const double views = static_cast<double>(kCmbofViews) * static_cast<double>(shapes.size());
  WordWeights g(static_cast<std::size_t>(words));
  for (int w = 0; w < words; ++w) g[w] = std::log(views / static_cast<double>(std::max<std::int64_t>(1, holding[w])));
  return g;
}

double cmbof_view_distance(const ViewHistograms& a, int view_a, const ViewHistograms& b, int view_b,
                           const WordWeights& word_weights) {
  check_pair(a, b, word_weights);
  check_views(view_a, view_b);
  return weighted_view_distance(a, view_a, weighted_mass(a, view_a, word_weights), b, view_b,
                                weighted_mass(b, view_b, word_weights), word_weights);
}

CmbofMatch cmbof_match(const ViewHistograms& a, const ViewHistograms& b, const WordWeights& word_weights) {
  check_pair(a, b, word_weights);
  std::array<double, kCmbofViews> mass_a, mass_b;
  for (int v = 0; v < kCmbofViews; ++v) {
    mass_a[v] = weighted_mass(a, v, word_weights);
    mass_b[v] = weighted_mass(b, v, word_weights);
  }
  // Each view of a meets 20 views of b: its counts go into a dense table once, and every pair then
  // walks b's words only (5x faster than merging two sorted lists per pair, whose branches do not
  // predict). The common words are still summed in ascending word order, term by term as
  // weighted_view_distance does, so the distances are the same to the bit.
  const PairTable& t = pair_table();
  thread_local std::vector<int> count_of_word;
  count_of_word.assign(static_cast<std::size_t>(a.vocabulary_size()), 0);
  PairDistances d;
  for (int va = 0; va < kCmbofViews; ++va) {
    const auto wa = a.words(va), ca = a.counts(va);
    for (std::size_t i = 0; i < wa.size(); ++i) count_of_word[wa[i]] = ca[i];
    for (const int p : t.pairs_with_a[va]) {
      const int vb = t.pairs[p].second;
      const auto wb = b.words(vb), cb = b.counts(vb);
      double common = 0.0;
      for (std::size_t j = 0; j < wb.size(); ++j)
        if (const int c = count_of_word[wb[j]]; c > 0) common += word_weights[wb[j]] * std::min(c, cb[j]);
      d[p] = weighted_distance_from_common(common, mass_a[va], mass_b[vb]);
    }
    for (const int w : wa) count_of_word[w] = 0;
  }
  return best_rotation(t, d);
}

double cmbof_distance(const ViewHistograms& a, const ViewHistograms& b, const WordWeights& word_weights) {
  return cmbof_match(a, b, word_weights).distance;
}

std::string to_bytes(const ViewHistograms& h) {
  if (h.views() != kCmbofViews) throw Error(kHistContext, "histograms are not built");
  std::string s = detail::blob_header(kMagic, kVersion);
  put_u32(s, static_cast<std::uint32_t>(h.vocabulary_size()));
  put_u32(s, kCmbofViews);
  for (int v = 0; v < kCmbofViews; ++v) put_u32(s, static_cast<std::uint32_t>(h.words(v).size()));
  for (int v = 0; v < kCmbofViews; ++v) {
    const auto w = h.words(v), c = h.counts(v);
    for (std::size_t k = 0; k < w.size(); ++k) {
      put_u32(s, static_cast<std::uint32_t>(w[k]));
      put_u32(s, static_cast<std::uint32_t>(c[k]));
    }
  }
  return s;
}

ViewHistograms view_histograms_from_bytes(std::string_view bytes) {
  constexpr std::size_t kHeader = 16 + 4 * kCmbofViews;
  detail::check_blob_header(bytes, 16, kMagic, kVersion, kHistContext, "histograms");
  const std::uint32_t vocabulary_size = get_u32(bytes, 8);
  if (vocabulary_size < 1 || vocabulary_size > (1u << 30)) throw Error(kHistContext, "bad vocabulary size");
  if (get_u32(bytes, 12) != kCmbofViews) throw Error(kHistContext, "the number of views is not 66");
  if (bytes.size() < kHeader) throw Error(kHistContext, "truncated");
  std::uint64_t entries = 0;
  std::vector<std::uint32_t> n(kCmbofViews);
  for (int v = 0; v < kCmbofViews; ++v) entries += n[v] = get_u32(bytes, 16 + 4 * v);
  detail::check_blob_size(bytes, kHeader + 8 * entries, entries, "entries", kHistContext);
  std::vector<std::vector<int>> words(kCmbofViews), counts(kCmbofViews);
  std::size_t at = kHeader;
  for (int v = 0; v < kCmbofViews; ++v)
    for (std::uint32_t k = 0; k < n[v]; ++k, at += 8) {
      const std::uint32_t w = get_u32(bytes, at), c = get_u32(bytes, at + 4);
      if (w >= vocabulary_size || c < 1 || c > (1u << 24)) throw Error(kHistContext, "bad entry in view " + std::to_string(v));
      words[v].push_back(static_cast<int>(w));
      counts[v].push_back(static_cast<int>(c));
    }
  return ViewHistograms(static_cast<int>(vocabulary_size), words, counts);  // checks the order
}

}  // namespace unfold::descriptor
