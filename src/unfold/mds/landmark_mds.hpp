#pragma once
// Landmark MDS (de Silva and Tenenbaum 2002): classical MDS on m landmarks, then every point placed
// by distance-based triangulation from its distances to the landmarks. O(m^3 + m n dims).
#include <Eigen/Core>
#include <vector>

namespace unfold::mds {

/// D_landmarks_to_all is m x n: row k holds the distances (input units) from landmark k to all n
/// points; landmark k is point landmark_ids[k] (distinct, in [0, n)), so the landmark distance
/// matrix is D_landmarks_to_all(:, landmark_ids), symmetrized. Landmarks are embedded by
/// classical_mds; point a is placed at x_a = -1/2 L# (delta_a - delta_mu), with delta_a its squared
/// distances to the landmarks, delta_mu the mean column of the squared landmark distance matrix and
/// L# = Lambda^{-1/2} V^T from its top `dims` eigenpairs. Landmarks land exactly on their classical
/// MDS positions; for Euclidean input in R^dims every point is exact up to an orthogonal transform.
/// Returns X (n x dims, input units) in the landmarks' principal axes, landmark centroid at the
/// origin. Dimensions with a non-positive eigenvalue are zero. Throws unfold::Error on bad shapes,
/// ids or non-finite distances.
Eigen::MatrixXd landmark_mds(const Eigen::MatrixXd& D_landmarks_to_all, const std::vector<int>& landmark_ids,
                             int dims = 3);

/// Distance-based triangulation from an arbitrary embedding Y (m x dims) of m landmarks: point a,
/// with distances D_landmarks_to_all(:, a) to the landmarks (m x n, input units), goes to the
/// least-squares solution of the linearized equations ||x - y_k||^2 = D_ka^2, i.e.
/// x = c - 1/2 (Yc^T Yc)^+ Yc^T (delta_a - s), Yc = Y - c, c the landmark centroid, s_k = ||y_k - c||^2.
/// Exact whenever the distances are Euclidean distances to the points Y. Returns n x dims.
/// Equals landmark_mds's formula when Y is a classical MDS of Euclidean landmark distances.
Eigen::MatrixXd triangulate_from_landmarks(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& D_landmarks_to_all);

}  // namespace unfold::mds
