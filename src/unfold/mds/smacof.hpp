#pragma once
// Least-squares (metric) MDS by SMACOF: iterated Guttman transforms, the stress majorization of
// de Leeuw used by Elad and Kimmel 2003 for geodesic canonical forms.
#include <Eigen/Core>
#include <vector>

namespace unfold::mds {

/// SMACOF's stopping rule and optional weights.
struct SmacofOptions {
  int max_iterations = 300;  ///< Guttman transforms at most
  /// Stop when (stress_prev - stress) <= tolerance * stress_prev (relative stress change), or when
  /// the stress is numerically zero (<= 1e-24 * sum w_ij D_ij^2).
  double tolerance = 1e-6;
  /// Optional weights W (k x k, symmetrized, >= 0, diagonal ignored); empty = all ones. The graph
  /// of positive weights must be connected. A zero weight makes the matching D entry unused
  /// (it may then be non-finite).
  Eigen::MatrixXd weights;
};

/// The embedding SMACOF ends with and its stress history.
struct SmacofResult {
  Eigen::MatrixXd X;            ///< k x dims embedding, same units as D, centred at the origin
  std::vector<double> stress;   ///< stress of X0 (after centering), then after every transform
  int iterations = 0;           ///< Guttman transforms applied (= stress.size() - 1)
  bool converged = false;       ///< stopped on the tolerance (not on max_iterations)
};

/// Stress sum_{i<j} w_ij (||x_i - x_j|| - D_ij)^2 (units of D squared) of the embedding X (k x dims)
/// for distances D (k x k, symmetrized) and weights W (k x k, or empty = all ones).
double stress(const Eigen::MatrixXd& D, const Eigen::MatrixXd& X, const Eigen::MatrixXd& W = {});

/// Minimizes the stress of X (k x dims) against D (k x k, input units) by SMACOF, starting from X0
/// (k x dims). An empty X0 (0 rows) starts from classical_mds(D, 3). Unweighted, each step is
/// X <- B(X) X / k; weighted, X <- V^+ B(X) X with V^+ applied through a Cholesky factorization of
/// V + 11^T/k (O(k^3) once, then O(k^2 dims) per step). The stress never increases (up to
/// rounding). Rows are processed in parallel (TBB); the result is deterministic.
/// Throws unfold::Error on inconsistent shapes, non-finite or negative used entries, or a
/// disconnected weight graph.
SmacofResult smacof(const Eigen::MatrixXd& D, const Eigen::MatrixXd& X0, const SmacofOptions& options = {});

/// Out-of-sample SMACOF: with the m landmarks fixed at Y (m x dims), each of n points, starting at
/// its row of X0 (n x dims), minimizes its own stress sum_k (||x - y_k|| - D_ka)^2 against them by
/// the one-free-point Guttman transform x <- mean_k (y_k + D_ka (x - y_k) / ||x - y_k||), which never
/// increases that stress; it stops on the same rule as smacof (relative change <= tolerance, or
/// max_iterations). D_landmarks_to_all is m x n (input units). Points in parallel (TBB),
/// deterministic. O(n m dims) per iteration. Returns n x dims. Throws unfold::Error on bad shapes
/// or non-finite input.
Eigen::MatrixXd smacof_out_of_sample(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& D_landmarks_to_all,
                                     const Eigen::MatrixXd& X0, int max_iterations = 300, double tolerance = 1e-6);

}  // namespace unfold::mds
