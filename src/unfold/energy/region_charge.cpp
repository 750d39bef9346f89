#include "unfold/energy/region_charge.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/common/incidence.hpp"
#include "unfold/common/shortest_paths.hpp"

namespace unfold::energy {

RegionCharge::RegionCharge(const Eigen::VectorXd& x_rest, const Eigen::MatrixXi& edges,
                           const Eigen::VectorXd& lengths, const Eigen::VectorXd& mass,
                           const RegionChargeOptions& options)
    : weight_(options.weight) {
  const std::string context = "region charge";
  if (options.regions < 1) throw Error(context, fmt::format("regions must be >= 1, got {}", options.regions));
  if (!(options.weight >= 0) || !std::isfinite(options.weight))
    throw Error(context, fmt::format("weight must be finite and >= 0, got {}", options.weight));
  if (!(options.width > 0) || !std::isfinite(options.width))
    throw Error(context, fmt::format("width must be finite and > 0, got {}", options.width));
  const int n = static_cast<int>(mass.size());
  if (x_rest.size() != 3 * n || edges.cols() != 2 || lengths.size() != edges.rows())
    throw Error(context, "sizes of rest dofs, edges, lengths and masses disagree");
  if (weight_ == 0.0) return;

  const Incidence edges_of = vertex_incidence(n, edges);

  // Farthest-point centres, starting from the vertex farthest from vertex 0 (deterministic).
  const int K = std::min(options.regions, n);
  std::vector<Eigen::VectorXd> distance;
  Eigen::VectorXd nearest = shortest_path_distances(edges_of, edges, lengths, 0);
  centres_.resize(K);
  double largest = 0.0;
  for (int k = 0; k < K; ++k) {
    int c = 0;
    for (int i = 0; i < n; ++i)
      if (std::isfinite(nearest[i]) && nearest[i] > nearest[c]) c = i;
    if (k == 0) nearest.setConstant(std::numeric_limits<double>::infinity());
    centres_[k] = c;
    distance.push_back(shortest_path_distances(edges_of, edges, lengths, c));
    for (int i = 0; i < n; ++i)
      if (std::isfinite(distance.back()[i])) largest = std::max(largest, distance.back()[i]);
    nearest = nearest.cwiseMin(distance.back());
  }
  const double sigma = options.width * largest;
  if (!(sigma > 0)) throw Error(context, "the tet mesh has no extent");
  a_.resize(K, n);
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < n; ++i) {
      const double d = distance[k][i];
      a_(k, i) = std::isfinite(d) ? mass[i] * std::exp(-0.5 * d * d / (sigma * sigma)) : 0.0;
    }
  A_ = a_.rowwise().sum();
  // A width far below the spacing of the vertices leaves a region its centre alone (the others'
  // weights vanish against it in double precision), and its moment is 0 at every pose: say so
  // here, naming the width. Two vertices of weight above 1e-12 of the peak keep it positive.
  for (int k = 0; k < K; ++k) {
    const double peak = a_.row(k).maxCoeff();
    if ((a_.row(k).array() > 1e-12 * peak).count() < 2)
      throw Error(context, fmt::format("region {} holds only its centre: the region width {:g} (--region-width) is "
                                       "too small for the spacing of this tet mesh's vertices",
                                       k, options.width));
  }
}

RegionCharge::Moments RegionCharge::moments(const Eigen::VectorXd& x) const {
  const Eigen::Index n = a_.cols(), K = a_.rows();
  const Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> X(x.data(), 3, n);
  Moments m;
  m.c = (X * a_.transpose()).array().rowwise() / A_.transpose().array();  // 3 x K
  // I_k = sum_i a_ki |x_i|^2 / A_k - |c_k|^2 (exact enough: the regions are centred near 0).
  const Eigen::VectorXd sq = X.colwise().squaredNorm().transpose();
  m.I = (a_ * sq).cwiseQuotient(A_) - m.c.colwise().squaredNorm().transpose();
  for (Eigen::Index k = 0; k < K; ++k)
    if (!(m.I[k] > 0)) throw Error("region charge", fmt::format("region {} collapsed to a point", k));
  return m;
}

double RegionCharge::energy(const Eigen::VectorXd& x) const {
  if (!active()) return 0.0;
  const Moments m = moments(x);
  return -(weight_ / (2.0 * regions())) * m.I.array().log().sum();
}

void RegionCharge::add_gradient(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& g) const {
  if (!active()) return;
  const Moments m = moments(x);
  const Eigen::Index n = a_.cols(), K = a_.rows();
  const double b = scale * weight_ / (2.0 * K);
  // dI_k/dx_i = 2 a_ki (x_i - c_k) / A_k, so dE/dx_i = -sum_k (2 b / (A_k I_k)) a_ki (x_i - c_k).
  const Eigen::VectorXd coef = (2.0 * b) * (A_.cwiseProduct(m.I)).cwiseInverse();  // K
  const Eigen::VectorXd w = a_.transpose() * coef;                                  // n: sum_k coef_k a_ki
  const Eigen::Matrix<double, 3, Eigen::Dynamic> cw = m.c * coef.asDiagonal() * a_;  // 3 x n
  for (Eigen::Index i = 0; i < n; ++i) g.segment<3>(3 * i) -= w[i] * x.segment<3>(3 * i) - cw.col(i);
}

void RegionCharge::hessian_parts(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& d,
                                 Eigen::MatrixXd& U) const {
  const Eigen::Index n = x.size() / 3, K = a_.rows();
  d = Eigen::VectorXd::Zero(n);
  U.resize(3 * n, active() ? 4 * K : 0);
  if (!active()) return;
  if (a_.cols() != n) throw Error("region charge", "dofs do not match the regions' vertices");
  const Moments m = moments(x);
  const double b = scale * weight_ / (2.0 * K);
  // E_k = -b log I_k: H = -(b / I) H_I + (b / I^2) g g^T, H_I = (2 / A) (diag(a) - a a^T / A) (x) I_3.
  U.setZero();
  for (Eigen::Index k = 0; k < K; ++k) {
    const double Ak = A_[k], Ik = m.I[k];
    d -= (2.0 * b / (Ak * Ik)) * a_.row(k).transpose();
    const double s = std::sqrt(2.0 * b / (Ak * Ak * Ik));
    const double t = std::sqrt(b) / Ik;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double aki = a_(k, i);
      for (int c = 0; c < 3; ++c) {
        U(3 * i + c, 4 * k + c) = s * aki;
        U(3 * i + c, 4 * k + 3) = t * 2.0 * aki * (x[3 * i + c] - m.c(c, k)) / Ak;
      }
    }
  }
}

}  // namespace unfold::energy
