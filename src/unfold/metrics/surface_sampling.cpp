#include "unfold/metrics/surface_sampling.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <random>
#include <vector>

#include "unfold/common/error.hpp"

namespace unfold::metrics {

Eigen::MatrixXd area_samples(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int k, std::uint64_t seed) {
  if (k < 1) throw Error("area samples: need at least one sample");
  if (V.cols() != 3 || F.cols() != 3 || F.rows() == 0) throw Error("area samples: empty surface");
  if (!V.allFinite()) throw Error("area samples: non-finite coordinates");
  if (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()) throw Error("area samples: face index out of range");
  std::vector<double> cumulative(F.rows());
  double total = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[f] = total;
  }
  if (!(total > 0)) throw Error("area samples: the surface has zero area");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd P(k, 3);
  for (int s = 0; s < k; ++s) {
    const double r = unit(rng) * total;
    const auto f = std::min<std::ptrdiff_t>(std::lower_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin(),
                                            F.rows() - 1);
    // Uniform in the triangle: the square root of the first variate folds the unit square onto it.
    const double u = std::sqrt(unit(rng)), v = unit(rng);
    P.row(s) = (1 - u) * V.row(F(f, 0)) + u * (1 - v) * V.row(F(f, 1)) + u * v * V.row(F(f, 2));
  }
  return P;
}

}  // namespace unfold::metrics
