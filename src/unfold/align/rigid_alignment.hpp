#pragma once
// Best rigid alignment of two point sets with known correspondence (Kabsch / Umeyama, no scale).
#include <Eigen/Core>

namespace unfold::align {

/// Rotation R (3x3, det +1) and translation t minimizing sum_i ||R a_i + t - b_i||^2 for
/// A, B both n x 3 with row i of A corresponding to row i of B.
void best_rigid_transform(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::Matrix3d& R,
                          Eigen::RowVector3d& t);

/// RMS of ||R a_i + t - b_i|| after the best rigid alignment (units of the inputs).
double aligned_rms_distance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

}  // namespace unfold::align
