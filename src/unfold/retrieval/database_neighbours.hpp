#pragma once
// The nearest neighbours of every database shape under CM-BOF, stored in the database so that a
// query re-ranked by shared neighbours (shared_neighbours.hpp) costs its own N matches and not the
// database's N^2 / 2: computed by `unfold index` and `unfold merge` after the vocabulary, like the
// histograms an "off-line process" leaves with every model.
#include <Eigen/Core>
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
/// Meta key of the CM-BOF distance matrix (idf weights) the lists come from: the fingerprint, a
/// line break, then the N x N matrix as distances.matrix holds it (little-endian float32,
/// row-major, shapes in MatchableShapes order: their names' natural order, which the fingerprint's
/// name set fixes). `unfold benchmark` with its default matcher reads
/// it instead of matching the database again (5 s for McGill's 255 shapes, 20 s for 506).
inline constexpr const char* kDistanceMatrixMetaKey = "cmbof_distance_matrix";
/// Databases of more shapes store the lists only (the matrix would take 4 N^2 bytes: 16 MB here).
inline constexpr int kMaxStoredMatrixShapes = 2048;

/// What update_neighbour_lists() did.
struct NeighbourListsUpdate {
  bool computed = false;  ///< false: the stored lists were still those of these histograms
  int shapes = 0;
  double seconds = 0;
};

/// Makes the stored lists those of the database's CM-BOF histograms with the idf word weights (the
/// query's default): when the stored fingerprint differs (or the matrix is missing, for up to
/// kMaxStoredMatrixShapes shapes), computes the full distance matrix (`progress` gets pairs done /
/// all) and stores every shape's kStoredNeighbours nearest and the matrix.
NeighbourListsUpdate update_neighbour_lists(ShapeDatabase& db,
                                            const std::function<void(std::int64_t, std::int64_t)>& progress = {});

/// The stored lists as indices into `shapes` (nearest_neighbour_lists' layout), when they were
/// computed for exactly these shapes, histograms and word weighting (equal fingerprints) and
/// are well formed; nullopt otherwise (another weighting, the correspondence cost, a database never
/// completed, lists not written by this code).
std::optional<std::vector<std::vector<int>>> stored_neighbour_lists(const ShapeDatabase& db,
                                                                   const MatchableShapes& shapes);

/// The stored distance matrix (N x N, N = shapes' count) when it was computed for exactly these
/// shapes, histograms and word weighting (equal fingerprints) and is well formed; nullopt
/// otherwise.
std::optional<Eigen::MatrixXf> stored_distance_matrix(const ShapeDatabase& db, const MatchableShapes& shapes);

}  // namespace unfold::retrieval
