// Tests of the stored CM-BOF neighbour lists (src/unfold/retrieval/database_neighbours): computed
// once, equal to the lists of the full distance matrix, and never used once the histograms or the
// word weighting differ from those they were computed for.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "unfold/common/error.hpp"
#include "unfold/descriptor/cmbof.hpp"
#include "unfold/retrieval/database_neighbours.hpp"
#include "unfold/retrieval/shared_neighbours.hpp"

namespace fs = std::filesystem;
using namespace unfold::retrieval;

namespace {

/// A shape with 66 views of 3 random words (of 20) each: histograms only.
ShapeRecord record_with_histograms(const std::string& name, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::vector<int>> words(66), counts(66);
  for (int v = 0; v < 66; ++v) {
    const int first = static_cast<int>(rng() % 6);
    words[v] = {first, first + 1 + static_cast<int>(rng() % 6), 13 + static_cast<int>(rng() % 7)};
    counts[v] = {1 + static_cast<int>(rng() % 3), 1 + static_cast<int>(rng() % 3), 1 + static_cast<int>(rng() % 3)};
  }
  ShapeRecord r;
  r.name = name;
  r.source_path = "/data/" + name;
  r.content_hash = "hash" + std::to_string(seed);
  r.settings = "{}";
  r.ok = true;
  r.histograms = unfold::descriptor::to_bytes(unfold::descriptor::ViewHistograms(20, words, counts));
  return r;
}

}  // namespace

TEST(DatabaseNeighbours, StoredListsFollowTheHistograms) {
  const fs::path dir = fs::temp_directory_path() / ("unfold-neighbours-test-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  ShapeDatabase db = ShapeDatabase::open(dir / "n.db", ShapeDatabase::Mode::read_write_create);
  for (unsigned s = 0; s < 8; ++s) db.put(record_with_histograms("s" + std::to_string(s), s));
  EXPECT_FALSE(stored_neighbour_lists(db, load_matchable_shapes(db, Matcher::cmbof)));

  const NeighbourListsUpdate first = update_neighbour_lists(db);
  EXPECT_TRUE(first.computed);
  EXPECT_EQ(first.shapes, 8);
  EXPECT_FALSE(update_neighbour_lists(db).computed);  // nothing changed

  const MatchableShapes shapes = load_matchable_shapes(db, Matcher::cmbof, WordWeighting::idf);
  const auto stored = stored_neighbour_lists(db, shapes);
  ASSERT_TRUE(stored);
  // The oracle, built from the stored bytes by hand rather than by the code the update runs: the
  // idf weights over all 8 shapes, every pair's weighted CM-BOF distance (as the float the matrix
  // holds), and per shape the others by distance, ties by index.
  std::vector<unfold::descriptor::ViewHistograms> h;
  for (unsigned s = 0; s < 8; ++s)
    h.push_back(unfold::descriptor::view_histograms_from_bytes(db.shape("s" + std::to_string(s), Columns::all)->histograms));
  std::vector<const unfold::descriptor::ViewHistograms*> all;
  for (const auto& x : h) all.push_back(&x);
  const unfold::descriptor::WordWeights weights = unfold::descriptor::inverse_view_frequency(all);
  EXPECT_EQ(shapes.word_weights, weights);
  ASSERT_EQ(shapes.names.size(), 8u);
  std::vector<std::vector<int>> expected(8);
  for (int i = 0; i < 8; ++i) {
    ASSERT_EQ(shapes.names[i], "s" + std::to_string(i));  // in name order
    std::vector<std::pair<float, int>> others;
    for (int j = 0; j < 8; ++j)
      if (j != i) others.emplace_back(static_cast<float>(unfold::descriptor::cmbof_distance(h[i], h[j], weights)), j);
    std::sort(others.begin(), others.end());
    for (const auto& [d, j] : others) expected[i].push_back(j);
  }
  EXPECT_EQ(*stored, expected);
  ASSERT_EQ(stored->front().size(), 7u);
  // The matrix the lists came from is stored too: the oracle's distances, as floats.
  const auto matrix = stored_distance_matrix(db, shapes);
  ASSERT_TRUE(matrix);
  ASSERT_EQ(matrix->rows(), 8);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      if (i != j) EXPECT_EQ((*matrix)(i, j), static_cast<float>(unfold::descriptor::cmbof_distance(h[i], h[j], weights)));
  EXPECT_FALSE(stored_distance_matrix(db, load_matchable_shapes(db, Matcher::cmbof, WordWeighting::none)));
  // A database whose lists predate the stored matrix gets it with the next update.
  db.set_meta(kDistanceMatrixMetaKey, "not a matrix");
  EXPECT_FALSE(stored_distance_matrix(db, shapes));
  EXPECT_TRUE(update_neighbour_lists(db).computed);
  EXPECT_EQ(stored_distance_matrix(db, shapes), matrix);

  // Lists of the idf distance are not those of the unweighted one.
  EXPECT_FALSE(stored_neighbour_lists(db, load_matchable_shapes(db, Matcher::cmbof, WordWeighting::none)));
  // One shape's histograms changed: stale until updated again.
  db.put(record_with_histograms("s3", 99));
  EXPECT_FALSE(stored_neighbour_lists(db, load_matchable_shapes(db, Matcher::cmbof)));
  EXPECT_FALSE(stored_distance_matrix(db, load_matchable_shapes(db, Matcher::cmbof)));
  EXPECT_TRUE(update_neighbour_lists(db).computed);
  EXPECT_TRUE(stored_neighbour_lists(db, load_matchable_shapes(db, Matcher::cmbof)));
  EXPECT_TRUE(stored_distance_matrix(db, load_matchable_shapes(db, Matcher::cmbof)));
  fs::remove_all(dir);
}

TEST(MatchableShapes, AnUnreadableStoredDescriptorNamesTheDatabaseAndTheShape) {
  const fs::path dir = fs::temp_directory_path() / ("unfold-matchable-test-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "m.db";
  {
    ShapeDatabase db = ShapeDatabase::open(path, ShapeDatabase::Mode::read_write_create);
    db.put(record_with_histograms("good.off", 1));
    ShapeRecord bad = record_with_histograms("bad.off", 2);
    bad.histograms.resize(bad.histograms.size() / 2);  // cut: malformed bytes
    db.put(bad);
  }
  const ShapeDatabase db = ShapeDatabase::open(path, ShapeDatabase::Mode::read_only);
  try {
    load_matchable_shapes(db, Matcher::cmbof);
    ADD_FAILURE() << "no error";
  } catch (const unfold::Error& e) {
    EXPECT_EQ(std::string(e.what()).find(path.string() + ": bad.off: view histograms"), 0u) << e.what();
  }
  fs::remove_all(dir);
}
