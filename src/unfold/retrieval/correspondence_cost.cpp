#include "unfold/retrieval/correspondence_cost.hpp"

#include "unfold/common/error.hpp"
#include "unfold/metrics/surface_sampling.hpp"
#include "unfold/retrieval/pairwise_matrix.hpp"

namespace unfold::retrieval {

Eigen::MatrixXd correspondence_samples(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                       const CorrespondenceCostOptions& options) {
  if (options.samples < 4) throw Error("correspondence cost: need at least 4 samples");
  Eigen::MatrixXd P;
  try {
    P = metrics::area_samples(V, F, options.samples, options.seed);
  } catch (const Error& e) {
    throw Error("correspondence cost", e.what());
  }
  P.rowwise() -= P.colwise().mean();
  const double rms = std::sqrt(P.squaredNorm() / P.rows());
  if (!(rms > 0)) throw Error("correspondence cost: all samples coincide");
  return P / rms;
}

double correspondence_cost(const Eigen::MatrixXd& samples_query, const Eigen::MatrixXd& samples_model,
                           const CorrespondenceCostOptions& options) {
  return align::align_rigidly(samples_query, samples_model, options.alignment).symmetric_mean_distance;
}

Eigen::MatrixXf correspondence_cost_matrix(const std::vector<Eigen::MatrixXd>& samples,
                                           const CorrespondenceCostOptions& options,
                                           const std::function<void(std::int64_t, std::int64_t)>& progress) {
  return symmetric_pairwise_matrix(
      static_cast<int>(samples.size()),
      [&](int i, int j) { return correspondence_cost(samples[i], samples[j], options); }, progress);
}

}  // namespace unfold::retrieval
