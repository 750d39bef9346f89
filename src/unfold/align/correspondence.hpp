#pragma once
// Vertex correspondence between two rigidly aligned shapes by closest points (Sec. 4.2.2).
#include <Eigen/Core>

#include "unfold/align/closest_points.hpp"

namespace unfold::align {

/// For every source vertex (rows of V_source_aligned, n x 3, already aligned to the target) the
/// index of the closest target vertex (rows of V_target, m x 3): an n-vector of 0-based indices.
/// The map is not injective in general (several source vertices may pick one target vertex).
Eigen::VectorXi correspond_closest_points(const Eigen::MatrixXd& V_source_aligned, const Eigen::MatrixXd& V_target);

/// Same against an existing kd-tree over the target vertices.
Eigen::VectorXi correspond_closest_points(const Eigen::MatrixXd& V_source_aligned, const ClosestPoints& target_tree);

}  // namespace unfold::align
