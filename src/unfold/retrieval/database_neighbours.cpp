#include "unfold/retrieval/database_neighbours.hpp"

#include <chrono>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "unfold/common/error.hpp"
#include "unfold/retrieval/retrieval_metrics.hpp"
#include "unfold/retrieval/shared_neighbours.hpp"
#include "unfold/common/json_text.hpp"

namespace unfold::retrieval {

NeighbourListsUpdate update_neighbour_lists(ShapeDatabase& db,
                                            const std::function<void(std::int64_t, std::int64_t)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  const MatchableShapes shapes = load_matchable_shapes(db, Matcher::cmbof, WordWeighting::idf);
  NeighbourListsUpdate update;
  update.shapes = static_cast<int>(shapes.names.size());
  const bool store_matrix = update.shapes >= 1 && update.shapes <= kMaxStoredMatrixShapes;
  if (stored_neighbour_lists(db, shapes) && (!store_matrix || stored_distance_matrix(db, shapes))) return update;
  const Eigen::MatrixXf D = distance_matrix(shapes.descriptors, Matcher::cmbof, shapes.word_weights, progress);
  if (store_matrix)
    db.set_meta(kDistanceMatrixMetaKey, shapes.fingerprint + "\n" + distance_matrix_bytes(D, kDistanceMatrixMetaKey));
  const auto lists = nearest_neighbour_lists(D, kStoredNeighbours);
  nlohmann::json by_name = nlohmann::json::object();
  for (std::size_t i = 0; i < lists.size(); ++i) {
    nlohmann::json names = nlohmann::json::array();
    for (const int j : lists[i]) names.push_back(shapes.names[j]);
    by_name[shapes.names[i]] = std::move(names);
  }
  db.set_meta(kNeighbourListsMetaKey,
              json_text(nlohmann::json{{"fingerprint", shapes.fingerprint}, {"count", kStoredNeighbours}, {"lists", by_name}}));
  update.computed = true;
  update.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return update;
}

std::optional<std::vector<std::vector<int>>> stored_neighbour_lists(const ShapeDatabase& db,
                                                                   const MatchableShapes& shapes) {
  if (shapes.fingerprint.empty()) return std::nullopt;
  const auto stored = db.meta(kNeighbourListsMetaKey);
  if (!stored) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(*stored, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("fingerprint") || j["fingerprint"] != shapes.fingerprint ||
      !j.contains("count") || j["count"] != kStoredNeighbours || !j.contains("lists"))
    return std::nullopt;
  std::unordered_map<std::string, int> index;
  for (std::size_t i = 0; i < shapes.names.size(); ++i) index[shapes.names[i]] = static_cast<int>(i);
  std::vector<std::vector<int>> lists(shapes.names.size());
  const std::size_t expected = std::min<std::size_t>(kStoredNeighbours, shapes.names.size() - 1);
  try {
    for (std::size_t i = 0; i < shapes.names.size(); ++i) {
      for (const auto& name : j["lists"].at(shapes.names[i])) lists[i].push_back(index.at(name.get<std::string>()));
      if (lists[i].size() != expected) return std::nullopt;
    }
  } catch (const std::exception&) {
    // Same fingerprint but unreadable lists (not written by this code): stale, so that
    // update_neighbour_lists replaces them and a query matches pairwise instead.
    return std::nullopt;
  }
  return lists;
}

std::optional<Eigen::MatrixXf> stored_distance_matrix(const ShapeDatabase& db, const MatchableShapes& shapes) {
  if (shapes.fingerprint.empty() || shapes.names.empty()) return std::nullopt;
  const auto stored = db.meta(kDistanceMatrixMetaKey);
  if (!stored) return std::nullopt;
  const std::size_t line = stored->find('\n');
  if (line == std::string::npos || std::string_view(*stored).substr(0, line) != shapes.fingerprint) return std::nullopt;
  try {
    return distance_matrix_from_bytes(std::string_view(*stored).substr(line + 1), kDistanceMatrixMetaKey,
                                      static_cast<int>(shapes.names.size()));
  } catch (const Error&) {
    return std::nullopt;  // not written by this code: matched again (and replaced by the next update)
  }
}

}  // namespace unfold::retrieval
