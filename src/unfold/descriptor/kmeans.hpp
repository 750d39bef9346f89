#pragma once
// k-means centres (cv::kmeans) shared by the visual vocabulary of CM-BOF and the heat-kernel bag of
// features: k-means++ seeding, one attempt, deterministic for a given input and seed.
#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace unfold::descriptor {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The k centres (k x d) of the rows of data (m x d, m >= k >= 1), after at most max_iterations
/// Lloyd iterations or once no centre moves by more than `epsilon`. OpenCV's global RNG is seeded
/// from seed and restored afterwards. Throws unfold::Error(context, ...) when k-means fails.
RowMatrixXf kmeans_centers(const RowMatrixXf& data, int k, std::uint64_t seed, int max_iterations, double epsilon,
                           const std::string& context);

}  // namespace unfold::descriptor
