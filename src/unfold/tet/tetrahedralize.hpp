#pragma once
// Tetrahedralization of a closed triangle surface that keeps the surface: input vertex i is
// output vertex i, and no Steiner points are added on the boundary.
#include <Eigen/Core>
#include <string>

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
};

/// Tetrahedralizes the volume enclosed by the surface (V: n x 3, F: m x 3).
/// Throws unfold::Error when no path succeeds.
TetrahedralizeResult tetrahedralize(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                    const TetrahedralizeOptions& options = {});

}  // namespace unfold::tet
