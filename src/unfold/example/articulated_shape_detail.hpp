#pragma once
// Internals of the built-in articulated example shape, exposed for tests and diagnostics.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "unfold/example/articulated_shape.hpp"

namespace unfold::example::detail {

/// The resolution (surface vertex budget) the generator uses for a requested target: targets are
/// clamped to [kMinTargetVertices, kMaxTargetVertices] and rounded to the nearest level of a
/// geometric ladder with 8 levels per doubling (so nearby targets share one mesh).
int articulated_shape_level_target(int target_vertices);
inline constexpr int kMinTargetVertices = 250;
inline constexpr int kMaxTargetVertices = 250000;

/// Which part each rest-mesh vertex belongs to: -1 body (torso, neck, head), 0..3 limbs
/// (0 left arm, 1 right arm, 2 left leg, 3 right leg; "left" = +x). Same vertex order as V.
std::vector<int> articulated_shape_part_labels(const ArticulatedShapeOptions& options);

/// Number of surface bumps (the geometric details).
int articulated_shape_bump_count();

/// Drops the cached rest meshes (the next call rebuilds them from scratch; for determinism tests).
void clear_articulated_shape_cache();

}  // namespace unfold::example::detail
