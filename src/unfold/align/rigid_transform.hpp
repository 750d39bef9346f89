#pragma once
// A rigid (optionally scaled, optionally mirrored) motion of 3D points stored as matrix rows.
#include <Eigen/Core>

namespace unfold::align {

/// x -> scale * R x + t for points stored as rows: V' = scale * V R^T + t.
/// R is a rotation (det +1) unless reflections were explicitly allowed (then det may be -1);
/// `scale` is 1 unless scale normalization was requested. t is in the units of the target.
struct RigidTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::RowVector3d t = Eigen::RowVector3d::Zero();
  double scale = 1.0;

  /// V (n x 3) moved by this transform (n x 3).
  Eigen::MatrixXd apply(const Eigen::MatrixXd& V) const { return ((scale * V) * R.transpose()).rowwise() + t; }

  /// The transform undoing this one (scale must be non-zero).
  RigidTransform inverse() const {
    RigidTransform inv;
    inv.R = R.transpose();
    inv.scale = 1.0 / scale;
    inv.t = -inv.scale * t * R;  // x = R^T (y - t) / s
    return inv;
  }
};

}  // namespace unfold::align
