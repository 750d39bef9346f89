#pragma once
// Heat kernel signatures [Sun, Ovsjanikov and Guibas 2009] and their bag of features [Bronstein,
// Bronstein, Guibas and Ovsjanikov 2011, "Shape Google"]: the descriptor-only retrieval baseline of
// the paper's Fig. 11, which compares shapes by intrinsic descriptors instead of canonical poses.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace unfold::descriptor {

/// The lowest eigenpairs of the Laplace-Beltrami operator, K phi = lambda M phi, with the P1
/// finite-element (cotangent) stiffness K and the lumped (barycentric) mass M.
struct LaplacianEigenbasis {
  Eigen::VectorXd values;   ///< k eigenvalues, ascending, in 1 / length^2 (the first ~0 per component)
  Eigen::MatrixXd vectors;  ///< n x k, M-orthonormal: phi_i^T M phi_j = delta_ij
  Eigen::VectorXd mass;     ///< n lumped vertex areas (a third of the adjacent faces' areas)
};

/// The `count` lowest eigenpairs of the surface (V n x 3, F m x 3) by shift-invert Lanczos
/// (Spectra) on M^-1/2 K M^-1/2. Throws unfold::Error when a vertex is in no face of positive area,
/// count is not in 1..n-2, or the eigensolver does not converge.
LaplacianEigenbasis laplacian_eigenbasis(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int count);

/// count times log-spaced from t_min to t_max (0 < t_min <= t_max, count >= 1).
Eigen::VectorXd log_spaced_times(double t_min, double t_max, int count);

/// The HKS, n x times.size(): h(x, t) = sum_i exp(-lambda_i t) phi_i(x)^2, divided by the heat
/// trace sum_i exp(-lambda_i t) as Sun et al. scale it, so every column has area-weighted mean
/// 1 / area and the time scales compare.
Eigen::MatrixXd heat_kernel_signature(const LaplacianEigenbasis& basis, const Eigen::VectorXd& times);

/// A vocabulary (words x d) of descriptors (rows of d columns) pooled over shapes: k-means centres
/// of max(words, min(all rows, max_training)) rows drawn uniformly by a generator seeded with seed
/// (so at least `words` rows, whatever max_training; max_training 0 means `words`). Throws
/// unfold::Error when there are fewer rows than words or the column counts differ.
Eigen::MatrixXd train_feature_vocabulary(const std::vector<const Eigen::MatrixXd*>& descriptors, int words,
                                         std::uint64_t seed = 1, int max_training = 100000);

/// The scale of soft quantization Bronstein et al. use: twice the median distance between the
/// words (rows of vocabulary, words x d).
double soft_quantization_sigma(const Eigen::MatrixXd& vocabulary);

/// Bag of features (Shape Google, Eq. 3-4): each descriptor row x votes theta_w(x) proportional to
/// exp(-||d(x) - p_w||^2 / (2 sigma^2)) (summing to 1 over the words), weighted by weights[x] (vertex
/// areas), and the sum is divided by the total weight: a histogram over the words summing to 1.
/// descriptors n x d, weights n, vocabulary words x d; returns `words` entries.
Eigen::VectorXd bag_of_features(const Eigen::MatrixXd& descriptors, const Eigen::VectorXd& weights,
                                const Eigen::MatrixXd& vocabulary, double sigma);

}  // namespace unfold::descriptor
