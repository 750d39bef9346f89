#pragma once
// The visual vocabulary of CM-BOF [Lian et al. 2010]: k-means centres ("visual words") of SIFT
// descriptors (128-D) of training shapes, and the assignment of descriptors to their nearest word.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "unfold/descriptor/sift_features.hpp"

namespace unfold::descriptor {

/// A CM-BOF codebook: k visual words, each the centre (128 floats, SIFT descriptor units 0..255)
/// of a k-means cluster of view features; a feature's word is its nearest centre.
class VisualVocabulary {
 public:
  using Centers = Eigen::Matrix<float, Eigen::Dynamic, 128, Eigen::RowMajor>;

  VisualVocabulary() = default;
  /// A vocabulary with the given word centres (k x 128, k >= 1, finite; descriptor units 0..255).
  /// Throws unfold::Error("visual vocabulary", ...) otherwise.
  explicit VisualVocabulary(Centers centers);

  /// k-means (cv::kmeans, k-means++ seeding, one attempt, at most max_iterations Lloyd iterations
  /// or until no centre moves by more than 1 descriptor unit) on the descriptors of all shapes, or
  /// on max_training_descriptors of them drawn uniformly without replacement by a generator seeded
  /// with seed. Deterministic for a given input and seed (OpenCV's RNG is seeded from it and
  /// restored afterwards). Cost is about (descriptors x words x 128) per iteration: the defaults
  /// take minutes, training is meant to be done once per database.
  /// Throws unfold::Error("visual vocabulary", ...) if there are fewer descriptors than words, a
  /// shape pointer is null or a parameter is out of range.
  static VisualVocabulary train(const std::vector<const ViewFeatures*>& shapes, int words = 1500,
                                std::uint64_t seed = 1, int max_training_descriptors = 200000,
                                int max_iterations = 20);

  /// Number of words (0 for a default-constructed vocabulary).
  int size() const { return static_cast<int>(centers_.rows()); }
  const Centers& centers() const { return centers_; }

  /// The nearest word (squared Euclidean distance, float arithmetic, ties to the lower index) of
  /// every descriptor row: a vector of features.rows() word ids in 0..size()-1.
  /// Throws unfold::Error("visual vocabulary", ...) for an empty vocabulary.
  Eigen::VectorXi assign(const ViewFeatures& features) const;

  /// The k nearest words of every descriptor row, nearest first (same metric and tie rule as
  /// assign; column 0 equals assign): features.rows() x k word ids. Multiple assignment lets two
  /// similar descriptors that fall on either side of a Voronoi border still share a word.
  /// Throws unfold::Error("visual vocabulary", ...) for an empty vocabulary or k outside 1..size().
  Eigen::MatrixXi assign_nearest(const ViewFeatures& features, int k) const;

 private:
  Centers centers_;
  Eigen::VectorXf squared_norms_;  // ||c||^2 per word
};

/// Little-endian binary form: "UFVV", u32 version (1), u32 words, u32 128, words x 128 float32.
std::string to_bytes(const VisualVocabulary& vocabulary);
/// Inverse of to_bytes. Throws unfold::Error("visual vocabulary", ...) on malformed bytes.
VisualVocabulary visual_vocabulary_from_bytes(std::string_view bytes);

}  // namespace unfold::descriptor
