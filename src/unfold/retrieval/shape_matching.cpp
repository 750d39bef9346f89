#include "unfold/retrieval/shape_matching.hpp"

#include <tbb/parallel_for.h>

#include "unfold/common/error.hpp"
#include "unfold/retrieval/pairwise_matrix.hpp"

namespace unfold::retrieval {

Matcher matcher_from_string(const std::string& name) {
  if (name == "cmbof") return Matcher::cmbof;
  if (name == "corr") return Matcher::correspondence;
  throw Error("--match", "unknown matcher '" + name + "' (expected cmbof or corr)");
}

std::string to_string(Matcher matcher) { return matcher == Matcher::cmbof ? "cmbof" : "corr"; }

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

double matching_distance(const MatchingDescriptor& a, const MatchingDescriptor& b, Matcher matcher) {
  return matcher == Matcher::cmbof ? descriptor::cmbof_distance(a.histograms, b.histograms)
                                   : correspondence_cost(a.samples, b.samples);
}

std::vector<double> query_distances(const MatchingDescriptor& query, const std::vector<MatchingDescriptor>& models,
                                    Matcher matcher) {
  std::vector<double> d(models.size());
  tbb::parallel_for(std::size_t(0), models.size(), [&](std::size_t j) { d[j] = matching_distance(query, models[j], matcher); });
  return d;
}

Eigen::MatrixXf distance_matrix(const std::vector<MatchingDescriptor>& shapes, Matcher matcher,
                                const std::function<void(std::int64_t, std::int64_t)>& progress) {
  return symmetric_pairwise_matrix(
      static_cast<int>(shapes.size()), [&](int i, int j) { return matching_distance(shapes[i], shapes[j], matcher); },
      progress);
}

MatchableShapes load_matchable_shapes(const ShapeDatabase& db, Matcher matcher) {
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
  tbb::parallel_for(std::size_t(0), records.size(),
                    [&](std::size_t i) { m.descriptors[i] = matching_descriptor(records[i], matcher); });
  return m;
}

}  // namespace unfold::retrieval
