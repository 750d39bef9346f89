#pragma once
// Tetrahedralization of a closed triangle surface that keeps the surface: input vertex i is
// output vertex i, and no Steiner points are added on the boundary.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace unfold::tet {

struct TetrahedralizeOptions {
  /// TetGen radius-edge quality bound (-q); 0 = no quality refinement (the paper's tet counts).
  double quality = 0.0;
  /// Optional maximum tet volume as a fraction of the enclosed volume (-a); 0 = none.
  double max_volume_fraction = 0.0;
  /// Allow repairs of the input (open or non-manifold surfaces, self-intersections) that
  /// move vertices slightly; without it such input is an error.
  bool repair = true;
  bool verbose = false;
};

struct TetrahedralizeResult {
  /// n_out x 3, first n rows are the input surface vertices (possibly moved by a repair).
  Eigen::MatrixXd V;
  /// k x 4, positively oriented tets.
  Eigen::MatrixXi T;
  /// Which path produced the mesh: "tetgen", "tetgen-after-repair", ... (see the .cpp).
  std::string path;
  /// Largest distance a surface vertex was moved by a repair (file units), 0 when none.
  double max_repair_displacement = 0.0;
  /// How many surface vertices a repair moved.
  int repaired_vertices = 0;
  /// Diagonal of the input's bounding box (file units), to read max_repair_displacement.
  double bbox_diagonal = 0.0;
  /// Intersecting face pairs and degenerate (zero-area) faces found in the input surface.
  int intersecting_pairs = 0;
  int degenerate_faces = 0;
  /// Surface edits that add or drop faces but move no vertex: faces added to close holes
  /// (no new vertices), faces dropped (repeated vertex index, duplicated faces).
  int filled_holes = 0;
  int added_faces = 0;
  int removed_faces = 0;
  /// Input vertices (indices < n) that no tet references: unreferenced input points outside
  /// the volume, or exact duplicates of another vertex. Their rows of V are kept unchanged.
  std::vector<int> isolated_vertices;
  /// True when the boundary triangles of T are exactly the input faces (as vertex sets).
  bool boundary_matches_input = false;
  /// One line per attempted path, e.g. "tetgen: failed (intersecting facets)".
  std::vector<std::string> attempts;
};

/// Tetrahedralizes the volume enclosed by the surface (V: n x 3, F: m x 3).
///
/// Path chain (result.path names the one that produced the mesh):
///  1. "tetgen": TetGen -pYJ on the input as given (faces that repeat a vertex index dropped),
///     when the surface has no intersecting or degenerate faces.
///  2. "tetgen-after-repair" (options.repair only): holes closed with faces on existing
///     vertices, then intersecting/degenerate faces removed by local Laplacian smoothing of
///     their vertices (growing k-ring), then TetGen. Moves few vertices by a small amount.
///  3. "delaunay-winding" (options.repair only, last resort): Delaunay tetrahedralization of
///     the vertices, tets kept whose centroid generalized winding number is > 0.5, plus for
///     every vertex left out the incident tet of largest winding number. Boundary may differ
///     from the input surface but uses only input vertices.
/// Every result has positively oriented tets (det[b-a, c-a, d-a] > 0) and no Steiner point on
/// the boundary. Without options.repair an open or non-manifold surface, or one TetGen rejects,
/// is an error. TetGen runs in a forked child process (TetGen 1.5 can crash after an error);
/// a crash or a run longer than 30 minutes counts as a failed path.
/// Throws unfold::Error when no path succeeds.
TetrahedralizeResult tetrahedralize(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                    const TetrahedralizeOptions& options = {});

/// The last-resort path on its own ("delaunay-winding"): Delaunay tetrahedralization of the
/// vertices (no new points), tets kept whose centroid has generalized winding number > 0.5
/// (sign taken from the surface's orientation), and for every vertex no kept tet uses, its
/// incident Delaunay tet of largest winding number. Works on any soup (open, self-intersecting);
/// the boundary of the result is then only close to the surface. Vertices used by no face and
/// outside the surface are left out (listed in isolated_vertices). options.quality and
/// max_volume_fraction are ignored.
TetrahedralizeResult tetrahedralize_by_winding_number(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                      const TetrahedralizeOptions& options = {});

}  // namespace unfold::tet
