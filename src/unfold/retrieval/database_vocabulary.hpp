#pragma once
// The CM-BOF visual vocabulary of a shape database, kept in step with its shapes: trained by
// k-means on the SIFT features of all indexed shapes, stored in the database with every shape's
// word histograms (Sec. 4.2.3: "each database model is already equipped with an histogram of
// visual word occurrences in an off-line process").
#include <cstdint>

#include "unfold/descriptor/visual_vocabulary.hpp"
#include "unfold/retrieval/shape_database.hpp"

namespace unfold::retrieval {

/// Size and training of the database's visual vocabulary.
struct VocabularyOptions {
  int words = 1500;                         ///< k of k-means (Lian et al. 2010; the public re-implementation)
  std::uint64_t seed = 1;                   ///< of the training subsample and the k-means seeding
  int max_training_descriptors = 200000;   ///< k-means runs on at most this many descriptors
};

/// What update_vocabulary() did.
struct VocabularyUpdate {
  bool trained = false;       ///< a new vocabulary was trained (false: the stored one was still valid)
  int shapes = 0;             ///< shapes it was trained on (ok shapes with features)
  int histograms = 0;         ///< histograms (re)computed
  double seconds = 0;
};

/// Meta keys used in the database.
inline constexpr const char* kVocabularyMetaKey = "cmbof_vocabulary";          ///< to_bytes(VisualVocabulary)
inline constexpr const char* kVocabularyTrainingMetaKey = "cmbof_vocabulary_training";  ///< what it was trained on

/// Makes the stored vocabulary match the database: when there is none, or the successfully
/// indexed shapes that have features (names, content hashes and settings) or the options differ
/// from those recorded with the stored vocabulary, trains a new one on all their features and
/// recomputes every shape's histograms; otherwise computes only the histograms that are missing. Histograms are written in one transaction, the
/// vocabulary and its record with them, so an interrupted update leaves the old state. Throws
/// unfold::Error(db path, ...) when no shape has features or there are fewer descriptors than words.
VocabularyUpdate update_vocabulary(ShapeDatabase& db, const VocabularyOptions& options = {});

/// The stored vocabulary. Throws unfold::Error(db path, "no CM-BOF vocabulary ...") when there is
/// none (the database was never completed by `unfold index` or `unfold merge`).
descriptor::VisualVocabulary stored_vocabulary(const ShapeDatabase& db);

}  // namespace unfold::retrieval
