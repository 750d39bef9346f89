#pragma once
// The nearest neighbours of every database shape under CM-BOF, stored in the database so that a
// query re-ranked by shared neighbours (shared_neighbours.hpp) costs its own N matches and not the
// database's N^2 / 2: computed by `unfold index` and `unfold merge` after the vocabulary, like the
// histograms an "off-line process" leaves with every model.
#include <optional>
#include <vector>

#include "unfold/retrieval/shape_database.hpp"
#include "unfold/retrieval/shape_matching.hpp"

namespace unfold::retrieval {

/// Meta key of the stored lists: JSON {"fingerprint": MatchableShapes::fingerprint, "count":
/// kStoredNeighbours, "lists": {name: [names of its nearest shapes, nearest first]}}.
inline constexpr const char* kNeighbourListsMetaKey = "cmbof_neighbour_lists";
/// Neighbours stored per shape: enough for an outside query's --shared-neighbours up to this.
inline constexpr int kStoredNeighbours = 32;

struct NeighbourListsUpdate {
  bool computed = false;  ///< false: the stored lists were still those of these histograms
  int shapes = 0;
  double seconds = 0;
};

/// Makes the stored lists those of the database's CM-BOF histograms with the idf word weights (the
/// query's default): when the stored fingerprint differs, computes the full distance matrix
/// (`progress` gets pairs done / all) and stores every shape's kStoredNeighbours nearest.
NeighbourListsUpdate update_neighbour_lists(ShapeDatabase& db,
                                            const std::function<void(std::int64_t, std::int64_t)>& progress = {});

/// The stored lists as indices into `shapes` (nearest_neighbour_lists' layout), when they were
/// computed for exactly these shapes, histograms and word weighting (equal fingerprints) and
/// are well formed; nullopt otherwise (another weighting, the correspondence cost, a database never
/// completed, lists not written by this code).
std::optional<std::vector<std::vector<int>>> stored_neighbour_lists(const ShapeDatabase& db,
                                                                   const MatchableShapes& shapes);

}  // namespace unfold::retrieval
