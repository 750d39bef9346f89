#pragma once
// Tetrahedralization of a closed triangle surface that keeps the surface: input vertex i is
// output vertex i, and no Steiner points are added on the boundary.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace unfold::tet {

/// How tetrahedralize() builds the tet mesh: TetGen's bounds and whether the input may be repaired.
struct TetrahedralizeOptions {
  /// TetGen radius-edge quality bound (-q); 0 = no quality refinement (the paper's tet counts).
  /// Otherwise at least 1: TetGen's refinement does not terminate below that (0.9 ran for minutes
  /// on a 1,500-vertex surface; 1.0 takes 0.2 s).
  double quality = 0.0;
  /// Optional maximum tet volume as a fraction of the enclosed volume (-a); 0 = none.
  double max_volume_fraction = 0.0;
  /// Allow repairs of the input (open or non-manifold surfaces, self-intersections) that
  /// move vertices slightly; without it such input is an error.
  bool repair = true;
  bool verbose = false;  ///< TetGen's own log and the stage's steps on stderr
};

/// The tet mesh and what it took to build it.
struct TetrahedralizeResult {
  /// n_out x 3, first n rows are the input surface vertices (possibly moved by a repair).
  Eigen::MatrixXd V;
  /// k x 4, positively oriented tets.
  Eigen::MatrixXi T;
  /// Which path produced the mesh: "tetgen", "tetgen-after-repair" or "delaunay-winding".
  std::string path;
  /// Largest distance a surface vertex was moved by a repair (file units), 0 when none.
  double max_repair_displacement = 0.0;
  /// How many surface vertices a repair moved.
  int repaired_vertices = 0;
  /// Diagonal of the input's bounding box (file units), to read max_repair_displacement.
  double bbox_diagonal = 0.0;
  /// Intersecting face pairs and degenerate (zero-area) faces found in the input surface
  /// (tetrahedralize only: tetrahedralize_by_winding_number does not look for them, 0 there).
  int intersecting_pairs = 0;
  int degenerate_faces = 0;
  /// Surface edits that add or drop faces but move no vertex: holes closed (filled_holes) with
  /// added_faces faces (no new vertices), faces dropped (repeated vertex index, duplicated faces).
  int filled_holes = 0;
  int added_faces = 0;
  int removed_faces = 0;
  /// Input vertices (indices < n) that no tet references: unreferenced input points outside
  /// the volume, or exact duplicates of another vertex (a boundary seam's vertices welded by the
  /// repair, coincident points the last-resort path merged), faces or no faces. Their rows of V
  /// are kept unchanged.
  std::vector<int> isolated_vertices;
  /// Same length as isolated_vertices: for each, a vertex that a tet uses and that had exactly the
  /// same input position (the one it was welded or merged into), or -1 when there is none. The
  /// surface's faces may still use an isolated vertex, so whoever moves the tet mesh should move
  /// it with its stand-in.
  std::vector<int> isolated_stand_ins;
  /// Flat tets (volume below 1e-12 of the longest edge cubed) that TetGen returned and that were
  /// dropped: they hold no volume. Their faces then show in the boundary of T.
  int dropped_flat_tets = 0;
  /// True when the boundary triangles of T are exactly the input faces as repaired (duplicates
  /// and faces repeating a vertex dropped, holes filled), as vertex sets.
  bool boundary_matches_input = false;
  /// One line per attempted path, e.g. "tetgen: failed (intersecting facets)".
  std::vector<std::string> attempts;
};

/// Tetrahedralizes the volume enclosed by the surface (V: n x 3, F: m x 3).
///
/// Path chain (result.path names the one that produced the mesh; result.attempts logs each):
///  1. "tetgen": TetGen -pYJ (plus -q/-a when asked) on the input as given (faces repeating a
///     vertex index dropped), when an exact test (CGAL) finds no intersecting or degenerate
///     faces and the surface is closed. On the 506 benchmark meshes this is the case for exactly
///     the 389 on which plain TetGen -pY succeeds.
///  2. "tetgen-after-repair" (options.repair only): duplicated faces dropped, boundary seams of
///     coincident vertices welded and holes closed with faces on existing vertices (no new
///     vertices); then intersecting/degenerate faces removed by moving the vertices near them:
///     rounds of umbrella (uniform Laplacian) smoothing of the k-ring of the defect vertices,
///     trying steps of 1/16 .. 1/2 and stopping at the first that leaves no defect; tangential
///     smoothing first (untangles fold-overs without shrinking), then from the original positions
///     full smoothing with growing k (separates touching parts). Then TetGen as in 1.
///  3. "delaunay-winding" (options.repair only, last resort): see tetrahedralize_by_winding_number.
/// Every result has positively oriented tets (det[b-a, c-a, d-a] > 0) and no Steiner point on
/// the boundary (checked). Without options.repair an open, non-manifold or self-intersecting
/// surface is an error. TetGen runs in a forked child process (TetGen 1.5 crashes with SIGSEGV
/// after reporting intersecting facets); a crash or a run longer than 30 minutes is a failed path.
/// Throws unfold::Error when no path succeeds.
TetrahedralizeResult tetrahedralize(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                    const TetrahedralizeOptions& options = {});

/// The last-resort path on its own ("delaunay-winding"): Delaunay tetrahedralization of the
/// vertices (no new points), tets kept whose centroid has generalized winding number > 0.5
/// (sign taken from the surface's orientation), and for every vertex no kept tet uses, its
/// incident Delaunay tet of largest winding number. Works on any soup (open, self-intersecting);
/// the boundary of the result is then only close to the surface. Vertices used by no face and
/// outside the surface are left out (listed in isolated_vertices). options.quality and
/// max_volume_fraction do not shape the result, but are checked as tetrahedralize checks them
/// (unfold::Error for a quality in (0, 1) or below 0, or a negative max_volume_fraction).
TetrahedralizeResult tetrahedralize_by_winding_number(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                                      const TetrahedralizeOptions& options = {});

}  // namespace unfold::tet
