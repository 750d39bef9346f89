#pragma once
// Built-in articulated test shapes: a body with limbs bent at joints and small surface bumps.
// Every pose of one resolution has the same connectivity and vertex order, so vertex i of one
// pose corresponds to vertex i of every other (like SCAPE).
#include <Eigen/Core>
#include <cstdint>

namespace unfold::example {

struct ArticulatedShapeOptions {
  /// Approximate number of surface vertices (the generator picks the nearest resolution it has).
  int target_vertices = 3000;
  /// Pose: 0 = limbs straight; other values give reproducible bent poses (joint angles drawn
  /// from this seed). Same resolution -> same vertex order in every pose.
  std::uint32_t pose_seed = 1;
  /// Amount of bending, 0..1 (1 = joints bent up to about 90 degrees).
  double bend = 0.7;
  /// Height of the surface bumps relative to the limb radius (the "details").
  double bump_height = 0.15;
};

/// A closed, manifold, consistently (outward) oriented triangle surface without self-intersections.
/// V: n x 3 (units: body length about 1), F: m x 3.
void articulated_shape(const ArticulatedShapeOptions& options, Eigen::MatrixXd& V, Eigen::MatrixXi& F);

}  // namespace unfold::example
