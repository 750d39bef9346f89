#pragma once
// Rectilinearity of a surface [Lian, Rosin and Sun 2010] and the rotation that maximizes it: the
// pose in which the surface's projections onto the three coordinate planes have the least total
// area. CM-BOF normalizes a shape's pose by PCA or by this rotation, whichever shows less
// silhouette (Lian et al. 2010); PCA alone is arbitrary about an axis of (nearly) equal variances,
// such as the plane of a spider's or an octopus' spread legs, where the rectilinear pose still
// lines the limbs up with the axes.
#include <Eigen/Core>

namespace unfold::align {

/// Sum over the triangles of F (m x 3) on V (n x 3, units) of the L1 norm of R times the triangle's
/// area vector (half the cross product of two edges): the summed areas of the surface's
/// projections onto the planes x = 0, y = 0, z = 0 after the rotation R (units^2; each triangle
/// counted once per plane, front and back faces alike).
double projected_area_l1(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::Matrix3d& R);

/// The search for the rectilinear frame (starts and evaluations).
struct RectilinearityOptions {
  /// Local searches (Nelder-Mead over a rotation vector) from this many seeded random rotations,
  /// plus one from the identity; the least projected area wins. The objective is piecewise smooth
  /// with many local minima (the public CM-BOF re-implementation uses 30 random starts).
  int starts = 30;
  unsigned seed = 1;
  int max_evaluations_per_start = 400;
};

/// The rotation of least projected area and what it achieves.
struct RectilinearFrame {
  /// Proper rotation (det +1) to apply to the centred points, p' = rotation p, that minimizes
  /// projected_area_l1 among the rotations the search visited.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double projected_area = 0;  ///< projected_area_l1 at rotation (units^2)
  double surface_area = 0;    ///< total area of the triangles (units^2)
  /// 3 (A / P - 2 / 3), A the area and P the projected area: 1 for a surface whose facets all
  /// face the axes (a box), lower for anything else (Lian et al.'s normalization).
  double rectilinearity = 0;
};

/// The rectilinear pose of the surface (V n x 3, F m x 3). Deterministic for given options.
/// Throws unfold::Error("rectilinearity", ...) for bad options, indices out of range, non-finite
/// coordinates or a surface of zero area.
RectilinearFrame rectilinear_frame(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                   const RectilinearityOptions& options = {});

}  // namespace unfold::align
