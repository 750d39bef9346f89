#pragma once
// Built-in articulated test shapes: a body with limbs bent at joints and small surface bumps.
// Every pose of one resolution has the same connectivity and vertex order, so vertex i of one
// pose corresponds to vertex i of every other (like SCAPE).
#include <Eigen/Core>
#include <cstdint>

namespace unfold::example {

/// Resolution, pose and surface detail of the built-in example shape.
struct ArticulatedShapeOptions {
  /// Approximate number of surface vertices (the generator picks the nearest resolution it has:
  /// 8 levels per doubling, clamped to 250..250000; the result is within about 10% of the target).
  /// The connectivity F and the vertex order depend on this resolution only.
  int target_vertices = 3000;
  /// Pose: 0 = limbs straight; other values give reproducible bent poses (joint angles drawn
  /// from this seed). Same resolution -> same vertex order in every pose.
  std::uint32_t pose_seed = 1;
  /// Amount of bending, 0..1 (1 = joints bent up to about 90 degrees; a negative value counts as
  /// 0, one above 1 bends further). For one seed the joint
  /// angles scale linearly with bend; a seed's pose is redrawn unless its skeleton keeps a
  /// clearance between limbs and body at bend 0.25, 0.5, 0.75 and 1.
  double bend = 0.7;
  /// Height of the surface bumps relative to the limb radius (the "details"); 0 = smooth,
  /// negative values give dents. Does not change F.
  double bump_height = 0.15;
};

/// A closed, manifold, consistently (outward) oriented triangle surface without self-intersections.
/// V: n x 3 (units: body length about 1), F: m x 3.
/// The shape is a humanoid (torso, neck, head, two arms, two legs; y up, torso centre at the
/// origin); each limb has a root joint and a middle joint. Deterministic; the rest mesh of each
/// resolution is built once per process (well under a second at 3K vertices) and cached.
void articulated_shape(const ArticulatedShapeOptions& options, Eigen::MatrixXd& V, Eigen::MatrixXi& F);

}  // namespace unfold::example
