#include "unfold/retrieval/database_vocabulary.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>

#include "unfold/common/error.hpp"
#include "unfold/descriptor/cmbof.hpp"
#include "unfold/descriptor/sift_features.hpp"

namespace unfold::retrieval {
namespace {

template <class F>
auto with_context(const ShapeDatabase& db, F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    throw Error(db.path().string(), e.what());
  }
}

}  // namespace

VocabularyUpdate update_vocabulary(ShapeDatabase& db, const VocabularyOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<ShapeRecord> shapes;
  for (ShapeRecord& r : db.shapes(Columns::features | Columns::histograms))
    if (r.ok && !r.features.empty()) shapes.push_back(std::move(r));
  if (shapes.empty()) throw Error(db.path().string(), "no indexed shape has CM-BOF features to train a vocabulary on");

  // What the vocabulary depends on: every training shape's identity, its settings (the
  // descriptor's version among them: features computed again mean another vocabulary) and the
  // training options.
  std::string training = fmt::format("words {} seed {} max {}\n", options.words, options.seed,
                                     options.max_training_descriptors);
  for (const ShapeRecord& r : shapes) training += r.name + " " + r.content_hash + " " + r.settings + "\n";
  const std::string training_key = sha256_hex(training);

  VocabularyUpdate update;
  update.shapes = static_cast<int>(shapes.size());
  std::vector<descriptor::ViewFeatures> features(shapes.size());
  tbb::parallel_for(std::size_t(0), shapes.size(), [&](std::size_t i) {
    features[i] = descriptor::view_features_from_bytes(shapes[i].features);
    std::string().swap(shapes[i].features);  // the stored bytes are not needed again: halves the peak
  });

  descriptor::VisualVocabulary vocabulary;
  const auto stored_key = db.meta(kVocabularyTrainingMetaKey);
  update.trained = !stored_key || *stored_key != training_key || !db.meta(kVocabularyMetaKey);
  if (update.trained) {
    std::vector<const descriptor::ViewFeatures*> pointers;
    for (const auto& f : features) pointers.push_back(&f);
    vocabulary = with_context(db, [&] {
      return descriptor::VisualVocabulary::train(pointers, options.words, options.seed, options.max_training_descriptors);
    });
  } else {
    vocabulary = stored_vocabulary(db);
  }

  std::vector<std::pair<std::int64_t, std::string>> histograms(shapes.size());
  tbb::parallel_for(std::size_t(0), shapes.size(), [&](std::size_t i) {
    if (update.trained || shapes[i].histograms.empty())
      histograms[i] = {shapes[i].id, descriptor::to_bytes(descriptor::cmbof_histograms(features[i], vocabulary))};
  });
  std::erase_if(histograms, [](const auto& h) { return h.second.empty(); });
  update.histograms = static_cast<int>(histograms.size());
  // One transaction: a query (or a crash) must never meet the new vocabulary beside histograms
  // of the old one, whose word ids mean other words.
  std::vector<std::pair<std::string, std::string>> meta;
  if (update.trained) {
    meta.emplace_back(kVocabularyMetaKey, descriptor::to_bytes(vocabulary));
    meta.emplace_back(kVocabularyTrainingMetaKey, training_key);
  }
  if (!histograms.empty() || !meta.empty()) db.set_histograms(histograms, meta);
  update.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return update;
}

descriptor::VisualVocabulary stored_vocabulary(const ShapeDatabase& db) {
  const auto bytes = db.meta(kVocabularyMetaKey);
  if (!bytes || bytes->empty()) {
    // A database of failed shapes only has nothing to train on: that, not an unfinished run, is
    // what its user needs to hear.
    const auto stored = db.shapes(Columns::summary);
    if (!stored.empty() && std::none_of(stored.begin(), stored.end(), [](const ShapeRecord& r) { return r.ok; }))
      throw Error(db.path().string(), fmt::format("no CM-BOF vocabulary: all {} stored shapes failed to index (`unfold "
                                                  "list --failed` shows why)",
                                                  stored.size()));
    throw Error(db.path().string(), "no CM-BOF vocabulary (run `unfold index` to completion or `unfold merge` on it)");
  }
  try {
    return descriptor::visual_vocabulary_from_bytes(*bytes);
  } catch (const Error& e) {
    throw Error(db.path().string(), e.what());
  }
}

}  // namespace unfold::retrieval
