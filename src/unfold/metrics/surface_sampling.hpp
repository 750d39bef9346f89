#pragma once
// Points drawn uniformly by area on a triangle surface (independent of how it is meshed).
#include <Eigen/Core>
#include <cstdint>

namespace unfold::metrics {

/// k points (k x 3, the units of V) uniform in area on the triangles F (m x 3) of V (n x 3): a
/// triangle by area, then a uniform point in it, from std::mt19937_64(seed). Deterministic.
/// Throws unfold::Error for k < 1, an empty or zero-area surface, bad indices or non-finite V.
Eigen::MatrixXd area_samples(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int k, std::uint64_t seed = 1);

}  // namespace unfold::metrics
