#include "unfold/retrieval/correspondence_cost.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <random>

#include "unfold/common/error.hpp"
#include "unfold/retrieval/pairwise_matrix.hpp"

namespace unfold::retrieval {

Eigen::MatrixXd correspondence_samples(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                       const CorrespondenceCostOptions& options) {
  if (options.samples < 4) throw Error("correspondence cost: need at least 4 samples");
  if (V.cols() != 3 || F.cols() != 3 || F.rows() == 0) throw Error("correspondence cost: empty surface");
  if (!V.allFinite()) throw Error("correspondence cost: non-finite coordinates");
  if (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()) throw Error("correspondence cost: face index out of range");
  // Cumulative triangle areas: a sample picks its triangle by area, then a uniform point in it.
  std::vector<double> cumulative(F.rows());
  double total = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[f] = total;
  }
  if (!(total > 0)) throw Error("correspondence cost: the surface has zero area");
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd P(options.samples, 3);
  for (int s = 0; s < options.samples; ++s) {
    const double r = unit(rng) * total;
    const auto f = std::min<std::ptrdiff_t>(std::lower_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin(),
                                            F.rows() - 1);
    // Uniform in the triangle: sqrt of the first variate folds the square onto it.
    const double u = std::sqrt(unit(rng)), v = unit(rng);
    P.row(s) = (1 - u) * V.row(F(f, 0)) + u * (1 - v) * V.row(F(f, 1)) + u * v * V.row(F(f, 2));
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
