#pragma once
// CM-BOF [Lian et al. 2010]: per view a bag-of-visual-words histogram of the SIFT features of the
// depth image, and the clock-matching distance between two shapes: the mean of the 66 per-view
// histogram distances, minimized over the 24 rotations of the octahedral group that permute the
// viewpoints (the principal axes' order and signs are ambiguous after pose normalization).
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "unfold/descriptor/sift_features.hpp"
#include "unfold/descriptor/view_sphere.hpp"
#include "unfold/descriptor/visual_vocabulary.hpp"

namespace unfold::descriptor {

/// The 66 word histograms of one shape, sparse, with raw counts (the number of SIFT features of
/// the view assigned to each word, as in Lian et al. and the public re-implementation; not
/// normalized: the view distance divides by the larger total instead). Immutable once built; it
/// also holds a bit-set form of every view for fast distances.
class ViewHistograms {
 public:
  ViewHistograms() = default;
  /// From per-view sparse histograms: words[v] strictly increasing word ids in 0..vocabulary_size-1,
  /// counts[v] the matching counts (>= 1); exactly 66 views. Throws unfold::Error("view histograms", ...)
  /// otherwise.
  ViewHistograms(int vocabulary_size, const std::vector<std::vector<int>>& words,
                 const std::vector<std::vector<int>>& counts);

  int vocabulary_size() const { return vocabulary_size_; }
  /// 66 for a built histogram set, 0 for a default-constructed one.
  int views() const { return offsets_.empty() ? 0 : static_cast<int>(offsets_.size()) - 1; }
  /// Sorted word ids of view v (0..65) with a non-zero count.
  std::span<const int> words(int v) const { return {word_.data() + offsets_[v], word_.data() + offsets_[v + 1]}; }
  /// Their counts.
  std::span<const int> counts(int v) const { return {count_.data() + offsets_[v], count_.data() + offsets_[v + 1]}; }
  /// Sum of the counts of view v (its number of features).
  int total(int v) const { return total_[v]; }

 private:
  friend struct CmbofKernel;
  int vocabulary_size_ = 0;
  std::vector<int> offsets_, word_, count_, total_;
  // Acceleration: bits_ (views x blocks_) = words with count >= 1; the excess (count - 1) of words
  // with count >= 2 as sorted (word, excess) lists at excess_offsets_.
  int blocks_ = 0;
  std::vector<std::uint64_t> bits_;
  std::vector<int> excess_offsets_, excess_word_, excess_count_;
};

/// The histograms of features (view ids 0..65) with every descriptor counted once in each of its
/// words_per_feature nearest words (1 = hard assignment, Lian et al.).
/// Throws unfold::Error("cmbof_histograms", ...) for a view id outside 0..65, an empty vocabulary
/// or words_per_feature outside 1..vocabulary size.
ViewHistograms cmbof_histograms(const ViewFeatures& features, const VisualVocabulary& vocabulary,
                                int words_per_feature = 1);

/// cmbof_features + cmbof_histograms: the CM-BOF descriptor of the surface V (n x 3), F (m x 3).
ViewHistograms cmbof_descriptor(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                const VisualVocabulary& vocabulary, const SiftOptions& options = {});

/// Distance between view view_a of a and view view_b of b, in [0, 1]:
/// 1 - sum_w min(h_a(w), h_b(w)) / max(sum h_a, sum h_b); 0 if both views are empty, 1 if one is.
/// Throws unfold::Error("cmbof distance", ...) for different vocabulary sizes or views out of range.
double cmbof_view_distance(const ViewHistograms& a, int view_a, const ViewHistograms& b, int view_b);

/// Result of clock matching.
struct CmbofMatch {
  double distance = 0.0;  ///< min over rotations of the mean view distance, in [0, 1]
  int rotation = 0;       ///< the minimizing entry of cmbof_view_permutations() (first on ties)
};

/// Clock matching: min over the 24 permutations p of cmbof_view_permutations() of
/// (1/66) sum_v cmbof_view_distance(a, v, b, p[v]). About 95 microseconds for ~100 features per
/// view and 1500 words on this project's machine (Cmbof.DistanceIsFast prints it). Throws unfold::Error("cmbof distance", ...) for different vocabulary
/// sizes or unbuilt histograms.
CmbofMatch cmbof_match(const ViewHistograms& a, const ViewHistograms& b);
/// cmbof_match(a, b).distance.
double cmbof_distance(const ViewHistograms& a, const ViewHistograms& b);

/// Per-word weights of the view distance: vocabulary-size entries, each finite and >= 0.
using WordWeights = std::vector<double>;

/// Inverse view frequency (the idf of tf-idf [Sivic and Zisserman 2003]) of every word over the 66
/// views of every histogram set in `shapes`: log(V / V_w), V = 66 x shapes, V_w = the views holding
/// word w (at least 1, so an unused word weighs log V). Words in most views (the silhouette's
/// straight edges, flat patches) say little about the shape and weigh little. Throws
/// unfold::Error("cmbof distance", ...) for no shapes, unbuilt histograms or mixed vocabulary sizes.
WordWeights inverse_view_frequency(const std::vector<const ViewHistograms*>& shapes);

/// The view distance with each word weighted: 1 - sum_w g_w min(h_a(w), h_b(w)) /
/// max(sum_w g_w h_a(w), sum_w g_w h_b(w)), in [0, 1]; 0 if both weighted sums are 0, 1 if one is.
/// With every g_w = 1 it is cmbof_view_distance. Throws unfold::Error("cmbof distance", ...) as
/// cmbof_view_distance does and for weights of the wrong size or negative or non-finite entries.
double cmbof_view_distance(const ViewHistograms& a, int view_a, const ViewHistograms& b, int view_b,
                           const WordWeights& word_weights);

/// Clock matching with the weighted view distance (cmbof_match with every g_w = 1).
/// About 5x slower than the unweighted kernel. Throws as the two above.
CmbofMatch cmbof_match(const ViewHistograms& a, const ViewHistograms& b, const WordWeights& word_weights);
/// cmbof_match(a, b, word_weights).distance.
double cmbof_distance(const ViewHistograms& a, const ViewHistograms& b, const WordWeights& word_weights);

/// Little-endian binary form: "UFVH", u32 version (1), u32 vocabulary size, u32 views (66),
/// views x u32 entry count, then per entry u32 word, u32 count.
std::string to_bytes(const ViewHistograms& histograms);
/// Inverse of to_bytes. Throws unfold::Error("view histograms", ...) on malformed bytes.
ViewHistograms view_histograms_from_bytes(std::string_view bytes);

}  // namespace unfold::descriptor
