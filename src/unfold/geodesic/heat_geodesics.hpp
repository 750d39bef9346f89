#pragma once
// Geodesic distances on triangle surfaces by the heat method (Crane, Weischedel, Wardetzky 2013):
// one backward-Euler heat step (M + t K) u = delta_source, the normalized field X = -grad u / |grad u|
// per face, then the Poisson problem K phi = (weak divergence of X); distance = phi - phi(source).
//
// Implementation choice: our own P1 finite-element assembly on CHOLMOD rather than
// CGAL::Heat_method_3. Both matrices are factorized once in the constructor and every source only
// costs two pairs of triangular solves plus O(faces) work, as with CGAL, but
//  * several sources can be solved at once as a multi-column right-hand side (on SCAPE mesh000
//    this costs about the same per source as single solves, ~3 ms);
//  * the solver is const and thread-safe, so callers may run sources in parallel;
//  * the input index space is kept as it is: unreferenced vertices, degenerate faces, several
//    components and non-manifold vertices/edges need no Surface_mesh (which rejects non-manifold
//    faces and would renumber vertices) and get a defined result (see surface_components.hpp);
//  * no CGAL template code lands in this translation unit (build time), and CHOLMOD (OpenBLAS)
//    scales to large meshes better than the Eigen simplicial LDLT CGAL uses (FACTS.md).
// Measured once on SCAPE mesh000 (12.5K vertices, busy machine): set-up 0.16-0.23 s CPU here vs
// 0.17 s wall for CGAL Direct; per source ~2-3 ms here vs 9-20 ms for CGAL.
// Distances are the "direct" heat method on the input triangulation (no intrinsic Delaunay
// refinement: CGAL's Intrinsic_Delaunay mode gave the same error on SCAPE), t = t_factor * h^2
// with h the mean edge length. Error against exact geodesics on SCAPE mesh000 from vertex 0:
// max 2.57 % (CGAL Direct: 2.56 %), mean 0.58 % of the largest distance (see
// bench/geodesic_bench; the test bounds are in tests/geodesic).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "unfold/geodesic/surface_components.hpp"

namespace unfold::geodesic {

/// The heat method's time step and boundary treatment.
struct HeatGeodesicsOptions {
  double t_factor = 1.0;  ///< heat time t = t_factor * (mean edge length)^2 (Crane et al.: 1)
  /// Surfaces with boundary: true = the heat step is the mean of its Neumann and Dirichlet (u = 0
  /// on the boundary) solutions (Crane et al., Sec. 3.4; one more factorization and solve per
  /// source). Measured in tests/geodesic: it lowers the largest error on a square from 3.1 % to
  /// 1.7 % of the largest distance but raises it on an open cylinder from 2.2 % to 3.4 %, hence
  /// off by default (Neumann only, as CGAL). Closed surfaces are not affected.
  bool average_boundary_conditions = false;
};

/// Heat-method geodesic distances [Crane et al. 2013] on one triangle mesh: the two sparse
/// systems are factorized once (CHOLMOD), then each source costs two solves. Distances are in V's
/// units.
class HeatGeodesics {
 public:
  /// Assembles and factorizes both systems for the surface V (n x 3), F (m x 3, 0-based): the
  /// only expensive step. Throws unfold::Error on malformed input (index out of range, F not
  /// m x 3) or a failed factorization.
  HeatGeodesics(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const HeatGeodesicsOptions& options = {});
  ~HeatGeodesics();
  HeatGeodesics(HeatGeodesics&&) noexcept;
  HeatGeodesics& operator=(HeatGeodesics&&) noexcept;
  HeatGeodesics(const HeatGeodesics&) = delete;
  HeatGeodesics& operator=(const HeatGeodesics&) = delete;

  /// Distances from `source` to every vertex (n entries, >= 0, 0 at the source, +inf outside the
  /// source's component). A source whose heat is below 1e-290 of its peak (underflow) on a whole
  /// face of its component (a shape about 400 mean edge lengths long at t_factor 1) is solved again with the
  /// Neumann heat step at 16, 256, ... times the heat time (each factorized once, when first
  /// needed), so the far end keeps growing instead of going flat. Throws on a source out of range.
  /// Thread-safe (const; the longer heat steps are built under a lock).
  Eigen::VectorXd distances(int source) const;
  /// Column j holds the distances from sources[j] (n x k); solved in blocks of columns.
  Eigen::MatrixXd distances(const std::vector<int>& sources) const;

  /// n, the rows of the V the solver was built on.
  int vertex_count() const;
  /// The connected components of (V, F) that the solves keep apart (distances across are +inf).
  const SurfaceComponents& components() const;
  /// Heat time t used.
  double time_step() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One-shot: HeatGeodesics(V, F).distances(source), V n x 3, F m x 3; n distances in V's units.
Eigen::VectorXd heat_geodesic_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int source);

}  // namespace unfold::geodesic
