#pragma once
// Internal helper of the example generator: meshes the zero level set of an implicit function
// into a closed, 2-manifold, outward-oriented triangle surface with well-shaped triangles.
// Single-threaded and deterministic (same input -> bit-identical output).
#include <Eigen/Core>
#include <functional>

namespace unfold::example::detail {

/// Implicit function: negative inside, positive outside, close to a signed distance near the
/// zero set (gradient norm about 1).
using ImplicitFunction = std::function<double(const Eigen::Vector3d&)>;

struct ImplicitMeshingOptions {
  /// Target edge length of the output triangles.
  double edge_length = 0.02;
  /// Spacing of the polygonization grid (should resolve the thinnest part: <= 1/3 of its radius).
  double grid_spacing = 0.01;
  /// Isotropic remeshing iterations (split / collapse / flip / relax / project).
  int remesh_iterations = 6;
  /// Rounds of the final quality pass (flips for the minimum angle + projected smoothing).
  int quality_rounds = 4;
  /// The quality pass stops once every triangle angle is at least this (degrees).
  double quality_min_angle_deg = 30.0;
  /// When non-zero, the polygonization grid is refined (up to three times) until the surface is
  /// one connected piece with this Euler characteristic (2 = a sphere).
  int expected_euler_characteristic = 2;
};

/// Polygonizes f = 0 inside the box [lo, hi] (f must be positive on the box boundary) with
/// marching tetrahedra, remeshes isotropically (vertices projected onto f = 0) and improves
/// the smallest angles. Output: V n x 3, F m x 3, outward oriented (normals towards f > 0).
void mesh_implicit_surface(const ImplicitFunction& f, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                           const ImplicitMeshingOptions& options, Eigen::MatrixXd& V, Eigen::MatrixXi& F);

/// Moves p onto f = 0 by a few Newton steps along the numerical gradient.
Eigen::Vector3d project_to_implicit(const ImplicitFunction& f, const Eigen::Vector3d& p, double step);

/// Unit outward normal of f at p (numerical gradient, central differences with the given step).
Eigen::Vector3d implicit_normal(const ImplicitFunction& f, const Eigen::Vector3d& p, double step);

}  // namespace unfold::example::detail
