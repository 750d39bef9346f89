#pragma once
// Point-to-point ICP [Besl and McKay 1992] of a source point set onto a target kd-tree.
#include <Eigen/Core>

#include "unfold/align/closest_points.hpp"
#include "unfold/align/rigid_transform.hpp"

namespace unfold::align {

/// When ICP stops.
struct IcpOptions {
  int max_iterations = 100;           ///< transform updates at most
  double relative_tolerance = 1e-6;   ///< stop when |d_prev - d| <= tol * d_prev (d = mean distance)
};

/// The transform ICP ends with and its fit.
struct IcpResult {
  RigidTransform transform;     ///< source -> target; best transform seen (lowest mean distance)
  double mean_distance = 0.0;   ///< mean closest-point distance of the moved source to the target (units)
  double rms_distance = 0.0;    ///< RMS of the same distances (what each ICP step minimizes)
  int iterations = 0;           ///< transform updates performed
  bool converged = false;       ///< stopped by the tolerance (or an exact fit), not by max_iterations
};

/// Point-to-point ICP: repeatedly matches every row of V_source (n x 3) moved by the current
/// transform to its closest target point, then solves the best rigid transform for those pairs
/// (best_rigid_transform, Kabsch). `start.scale` is kept fixed; a mirrored start (det R = -1)
/// stays mirrored (ICP then runs on the mirrored source), so ICP only refines, never flips.
/// Cost per iteration: n kd-tree queries (parallel) plus O(n).
IcpResult icp(const Eigen::MatrixXd& V_source, const ClosestPoints& target_tree, const RigidTransform& start = {},
              const IcpOptions& options = {});

}  // namespace unfold::align
