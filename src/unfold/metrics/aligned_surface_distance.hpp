#pragma once
// How close two canonical poses of one shape are when their meshes differ (resolution, sampling):
// the symmetric mean surface-to-surface distance after the best rigid alignment, relative to size.
#include <Eigen/Core>

namespace unfold::metrics {

/// Samples and alignment of aligned_surface_distance().
struct AlignedSurfaceDistanceOptions {
  int samples = 5000;              ///< area samples per surface (surface_sampling)
  bool allow_reflections = false;  ///< MDS forms are defined up to a reflection: allow it for them
};

/// Aligns surface B (V_b n_b x 3, F_b m_b x 3) rigidly to surface A (V_a n_a x 3, F_a m_a x 3;
/// PCA hypotheses + ICP on the vertices,
/// align::align_rigidly with area-weighted frames), then returns (mean distance from A's area
/// samples to B's triangles + mean from B's samples to A's triangles) / 2 / sqrt(area of A):
/// exact point-to-triangle distances (CGAL AABB tree), so a coarse and a fine mesh of one surface
/// are at distance ~0 (vertex-to-vertex distances would be biased by the coarse edge length).
/// Dimensionless. Throws unfold::Error for empty or zero-area surfaces.
double aligned_surface_distance(const Eigen::MatrixXd& V_a, const Eigen::MatrixXi& F_a, const Eigen::MatrixXd& V_b,
                                const Eigen::MatrixXi& F_b, const AlignedSurfaceDistanceOptions& options = {});

}  // namespace unfold::metrics
