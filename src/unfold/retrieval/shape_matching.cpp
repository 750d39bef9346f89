#include "unfold/retrieval/shape_matching.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

#include "unfold/common/error.hpp"
#include "unfold/retrieval/pairwise_matrix.hpp"

namespace unfold::retrieval {

Matcher matcher_from_string(const std::string& name) {
  if (name == "cmbof") return Matcher::cmbof;
  if (name == "corr") return Matcher::correspondence;
  throw Error("--match", "unknown matcher '" + name + "' (expected cmbof or corr)");
}

std::string to_string(Matcher matcher) { return matcher == Matcher::cmbof ? "cmbof" : "corr"; }

WordWeighting word_weighting_from_string(const std::string& name) {
  if (name == "idf") return WordWeighting::idf;
  if (name == "none") return WordWeighting::none;
  throw Error("--word-weights", "unknown word weighting '" + name + "' (expected idf or none)");
}

std::string to_string(WordWeighting weighting) { return weighting == WordWeighting::idf ? "idf" : "none"; }

Columns matcher_columns(Matcher matcher) {
  return matcher == Matcher::cmbof ? Columns::histograms : Columns::geometry;
}

MatchingDescriptor matching_descriptor(const ShapeRecord& record, Matcher matcher) {
  MatchingDescriptor d;
  try {
    if (matcher == Matcher::cmbof) {
      if (record.histograms.empty()) throw Error("no CM-BOF histograms (the index was not completed)");
      d.histograms = descriptor::view_histograms_from_bytes(record.histograms);
    } else {
      d.samples = correspondence_samples(record.V, record.F);
    }
  } catch (const Error& e) {
    throw Error(record.name, e.what());
  }
  return d;
}

double matching_distance(const MatchingDescriptor& a, const MatchingDescriptor& b, Matcher matcher,
                         const descriptor::WordWeights& word_weights) {
  if (matcher == Matcher::correspondence) return correspondence_cost(a.samples, b.samples);
  return word_weights.empty() ? descriptor::cmbof_distance(a.histograms, b.histograms)
                              : descriptor::cmbof_distance(a.histograms, b.histograms, word_weights);
}

std::vector<double> query_distances(const MatchingDescriptor& query, const std::vector<MatchingDescriptor>& models,
                                    Matcher matcher, const descriptor::WordWeights& word_weights) {
  std::vector<double> d(models.size());
  tbb::parallel_for(std::size_t(0), models.size(),
                    [&](std::size_t j) { d[j] = matching_distance(query, models[j], matcher, word_weights); });
  return d;
}

Eigen::MatrixXf distance_matrix(const std::vector<MatchingDescriptor>& shapes, Matcher matcher,
                                const descriptor::WordWeights& word_weights,
                                const std::function<void(std::int64_t, std::int64_t)>& progress) {
  return symmetric_pairwise_matrix(
      static_cast<int>(shapes.size()),
      [&](int i, int j) { return matching_distance(shapes[i], shapes[j], matcher, word_weights); }, progress);
}

MatchableShapes load_matchable_shapes(const ShapeDatabase& db, Matcher matcher, WordWeighting weighting) {
  MatchableShapes m;
  std::vector<ShapeRecord> records;
  for (ShapeRecord& r : db.shapes(matcher_columns(matcher))) {
    if (!r.ok) {
      ++m.failed;
      continue;
    }
    m.names.push_back(r.name);
    m.labels.push_back(r.label);
    m.sources.push_back(r.source_path);
    records.push_back(std::move(r));
  }
  m.descriptors.resize(records.size());
  // A stored descriptor that cannot be read is the database's problem: name it before the shape.
  try {
    tbb::parallel_for(std::size_t(0), records.size(),
                      [&](std::size_t i) { m.descriptors[i] = matching_descriptor(records[i], matcher); });
  } catch (const Error& e) {
    throw Error(db.path().string(), e.what());
  }
  if (matcher == Matcher::cmbof && weighting == WordWeighting::idf && !m.descriptors.empty()) {
    std::vector<const descriptor::ViewHistograms*> histograms;
    for (const auto& d : m.descriptors) histograms.push_back(&d.histograms);
    m.word_weights = descriptor::inverse_view_frequency(histograms);
  }
  if (matcher == Matcher::cmbof) {
    std::vector<std::size_t> by_name(records.size());
    std::iota(by_name.begin(), by_name.end(), std::size_t(0));
    std::sort(by_name.begin(), by_name.end(), [&](std::size_t a, std::size_t b) { return records[a].name < records[b].name; });
    // The version names the distance's definition: bump it when the kernel or the weights change.
    std::string hashed = "cmbof-distance-1 " + to_string(weighting) + "\n";
    for (const std::size_t i : by_name)
      hashed += records[i].name + " " + sha256_hex(records[i].histograms) + "\n";
    m.fingerprint = sha256_hex(hashed);
  }
  return m;
}

}  // namespace unfold::retrieval
