#include "unfold/energy/unfolding_problem.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "unfold/common/error.hpp"
#include "unfold/common/incidence.hpp"
#include "unfold/energy/tet_volume.hpp"

namespace unfold::energy {

const char* charge_form_name(ChargeForm form) { return form == ChargeForm::log ? "log" : "linear"; }

std::optional<ChargeForm> charge_form_from_name(std::string_view name) {
  for (ChargeForm form : {ChargeForm::linear, ChargeForm::log})
    if (name == charge_form_name(form)) return form;
  return std::nullopt;
}

double alpha_calibration(ChargeForm form) {
  return form == ChargeForm::log ? kAlphaCalibrationLog : kAlphaCalibration;
}

UnfoldingProblem::UnfoldingProblem(const Eigen::MatrixXd& V_rest, const Eigen::MatrixXi& T, double alpha,
                                   const Eigen::MatrixXi& virtual_edges, ChargeForm charge)
    : n_(static_cast<int>(V_rest.rows())), alpha_(alpha), charge_(charge), T_(T) {
  if (n_ < 4 || T.rows() == 0) throw Error("unfolding needs a tet mesh with at least one tet");
  if (!(alpha > 0) || !std::isfinite(alpha)) throw Error(fmt::format("alpha must be positive, got {}", alpha));
  if (T.cols() != 4 || T.minCoeff() < 0 || T.maxCoeff() >= n_) throw Error("tet indices out of range");
  if (V_rest.cols() != 3) throw Error(fmt::format("rest positions must be n x 3, got {} columns", V_rest.cols()));
  if (!V_rest.allFinite()) throw Error("rest positions contain NaN or infinity");

  const Eigen::VectorXd vol = tet_volumes(V_rest, T);
  const double total_volume = vol.sum();
  for (Eigen::Index t = 0; t < vol.size(); ++t)
    if (!(vol[t] > 1e-14 * std::abs(total_volume / vol.size())))
      throw Error(fmt::format("input tet {} is {} (volume {:.3g})", t, vol[t] < 0 ? "inverted" : "degenerate", vol[t]));
  const std::vector<char> used = used_vertices(n_, T);
  const auto unused = std::count(used.begin(), used.end(), 0);
  if (unused > 0) throw Error(fmt::format("{} vertices belong to no tet", unused));

  c0_ = V_rest.colwise().mean();
  L_ = std::cbrt(total_volume);
  x_rest_ = dofs(V_rest);
  const double L3 = L_ * L_ * L_;
  tet_rest_ = vol / L3;
  eps_ = tet_rest_.minCoeff() / 100.0;
  ring_rest_ = sum_over_one_rings(T, tet_rest_, n_);

  // Unique edges: sort the 6 k candidate pairs once, then give every tet its 6 edge ids.
  const Eigen::Index k = T.rows();
  std::vector<std::pair<std::int64_t, std::int64_t>> keyed(6 * k);  // (key, slot)
  for (Eigen::Index t = 0; t < k; ++t)
    for (int e = 0; e < 6; ++e) {
      const std::int64_t a = T(t, kTetEdgeVertices[e][0]), b = T(t, kTetEdgeVertices[e][1]);
      keyed[6 * t + e] = {std::min(a, b) * n_ + std::max(a, b), 6 * t + e};
    }
  std::sort(keyed.begin(), keyed.end());
  tet_edges_.resize(k, 6);
  std::vector<std::int64_t> edge_keys;
  for (const auto& [key, slot] : keyed) {
    if (edge_keys.empty() || edge_keys.back() != key) edge_keys.push_back(key);
    tet_edges_(slot / 6, slot % 6) = static_cast<int>(edge_keys.size() - 1);
  }
  const Eigen::Index e_count = static_cast<Eigen::Index>(edge_keys.size());
  edges_.resize(e_count, 2);
  edge_rest_.resize(e_count);
  Eigen::VectorXd edge_volume = Eigen::VectorXd::Zero(e_count);
  for (Eigen::Index e = 0; e < e_count; ++e) {
    edges_(e, 0) = static_cast<int>(edge_keys[e] / n_);
    edges_(e, 1) = static_cast<int>(edge_keys[e] % n_);
    edge_rest_[e] = (x_rest_.segment<3>(3 * edges_(e, 0)) - x_rest_.segment<3>(3 * edges_(e, 1))).norm();
  }
  for (Eigen::Index t = 0; t < k; ++t)
    for (int e = 0; e < 6; ++e) edge_volume[tet_edges_(t, e)] += tet_rest_[t] / 6.0;
  const double V_total = tet_rest_.sum();  // = 1 up to rounding
  edge_weight_ = (alpha_calibration(charge) * alpha) * edge_volume.array() / (V_total * edge_rest_.array().square());

  if (virtual_edges.size() == 0) return;
  if (virtual_edges.cols() != 2 || virtual_edges.minCoeff() < 0 || virtual_edges.maxCoeff() >= n_)
    throw Error("virtual edges must be m x 2 vertex indices in range");
  std::vector<std::int64_t> added;  // in input order
  std::unordered_set<std::int64_t> seen;
  // A pair at (nearly) the same rest position has no strain to keep: its weight, that of a mean
  // tet edge at its rest length, would be infinite (NaN energies) or absurdly stiff.
  const double min_rest = 1e-6 * edge_rest_.head(e_count).mean();
  for (Eigen::Index v = 0; v < virtual_edges.rows(); ++v) {
    const std::int64_t a = std::min(virtual_edges(v, 0), virtual_edges(v, 1));
    const std::int64_t b = std::max(virtual_edges(v, 0), virtual_edges(v, 1));
    const std::int64_t key = a * n_ + b;
    if (a == b || std::binary_search(edge_keys.begin(), edge_keys.end(), key) || !seen.insert(key).second) continue;
    if ((x_rest_.segment<3>(3 * a) - x_rest_.segment<3>(3 * b)).norm() < min_rest) continue;
    added.push_back(key);
  }
  virtual_edges_ = static_cast<int>(added.size());
  edges_.conservativeResize(e_count + virtual_edges_, 2);
  edge_rest_.conservativeResize(e_count + virtual_edges_);
  edge_weight_.conservativeResize(e_count + virtual_edges_);
  for (int v = 0; v < virtual_edges_; ++v) {
    const Eigen::Index e = e_count + v;
    edges_(e, 0) = static_cast<int>(added[v] / n_);
    edges_(e, 1) = static_cast<int>(added[v] % n_);
    edge_rest_[e] = (x_rest_.segment<3>(3 * edges_(e, 0)) - x_rest_.segment<3>(3 * edges_(e, 1))).norm();
    // A mean tet edge's strain weight (V_e = V / e) at this rest length.
    edge_weight_[e] = alpha_calibration(charge) * alpha / (double(e_count) * edge_rest_[e] * edge_rest_[e]);
  }
}

Eigen::MatrixXd UnfoldingProblem::positions(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd V(n_, 3);
  for (int i = 0; i < n_; ++i) V.row(i) = L_ * x.segment<3>(3 * i).transpose() + c0_;
  return V;
}

Eigen::VectorXd UnfoldingProblem::dofs(const Eigen::MatrixXd& V) const {
  Eigen::VectorXd x(3 * V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) x.segment<3>(3 * i) = ((V.row(i) - c0_) / L_).transpose();
  return x;
}

ChargeDerivatives UnfoldingProblem::charge_derivatives(double I) const {
  if (charge_ == ChargeForm::log) return {-0.5 * std::log(I), -0.5 / I, 0.5 / (I * I)};
  return {-0.5 * I, -0.5, 0.0};
}

double UnfoldingProblem::charge_energy(const Eigen::VectorXd& x) const {
  return charge_derivatives(x.squaredNorm() / n_).value;
}

double UnfoldingProblem::spring_energy(const Eigen::VectorXd& x) const {
  double E = 0;
  for (Eigen::Index e = 0; e < edges_.rows(); ++e) {
    const double l = (x.segment<3>(3 * edges_(e, 0)) - x.segment<3>(3 * edges_(e, 1))).norm();
    E += 0.5 * edge_weight_[e] * (l - edge_rest_[e]) * (l - edge_rest_[e]);
  }
  return E;
}

double UnfoldingProblem::energy(const Eigen::VectorXd& x) const {
  return charge_energy(x) + spring_energy(x) + region_.energy(x) + guide_.energy(x);
}

void UnfoldingProblem::add_energy_gradient(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& g) const {
  g.noalias() += (2.0 * scale * charge_derivatives(x.squaredNorm() / n_).d1 / n_) * x;
  add_spring_gradient(x, scale, g);
  region_.add_gradient(x, scale, g);
  guide_.add_gradient(x, scale, g);
}

void UnfoldingProblem::set_region_charge(const RegionChargeOptions& options) {
  // Vertex masses: a quarter of the rest one-ring volume (the tets' volume shared by their corners).
  region_ = RegionCharge(x_rest_, edges_.topRows(edges_.rows() - virtual_edges_),
                         edge_rest_.head(edges_.rows() - virtual_edges_), ring_rest_ / 4.0, options);
}

void UnfoldingProblem::add_spring_gradient(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& g) const {
  for (Eigen::Index e = 0; e < edges_.rows(); ++e) {
    const int i = edges_(e, 0), j = edges_(e, 1);
    const Eigen::Vector3d d = x.segment<3>(3 * i) - x.segment<3>(3 * j);
    const double l = d.norm();
    if (l == 0) continue;
    const Eigen::Vector3d gi = (scale * edge_weight_[e] * (l - edge_rest_[e]) / l) * d;
    g.segment<3>(3 * i) += gi;
    g.segment<3>(3 * j) -= gi;
  }
}

Eigen::Matrix3d UnfoldingProblem::spring_hessian_block(Eigen::Index e, const Eigen::Ref<const Eigen::VectorXd>& x,
                                                      double scale, bool compression) const {
  const Eigen::Vector3d d = x.segment<3>(3 * edges_(e, 0)) - x.segment<3>(3 * edges_(e, 1));
  const double len = d.norm();
  if (len == 0) return Eigen::Matrix3d::Zero();
  const Eigen::Vector3d u = d / len;
  const double r = edge_rest_[e];
  const double transverse = compression ? 1.0 - r / len : std::max(0.0, 1.0 - r / len);
  return scale * edge_weight_[e] * (transverse * Eigen::Matrix3d::Identity() + (r / len) * u * u.transpose());
}

Eigen::VectorXd UnfoldingProblem::tet_volumes_of(const Eigen::VectorXd& x) const {
  Eigen::VectorXd vol(T_.rows());
  for (Eigen::Index t = 0; t < T_.rows(); ++t)
    vol[t] = tet_volume(x.segment<3>(3 * T_(t, 0)), x.segment<3>(3 * T_(t, 1)), x.segment<3>(3 * T_(t, 2)),
                        x.segment<3>(3 * T_(t, 3)));
  return vol;
}

Eigen::VectorXd UnfoldingProblem::one_ring_volumes_of(const Eigen::VectorXd& x) const {
  return sum_over_one_rings(T_, tet_volumes_of(x), n_);
}

UnfoldingProblem::ConstraintReport UnfoldingProblem::check_constraints(const Eigen::VectorXd& x) const {
  ConstraintReport r;
  const Eigen::VectorXd vol = tet_volumes_of(x);
  const Eigen::VectorXd ring = sum_over_one_rings(T_, vol, n_);
  r.max_relative_volume_error = (ring.array() / ring_rest_.array() - 1.0).abs().maxCoeff();
  r.min_tet_volume_over_eps = vol.minCoeff() / eps_;
  r.inverted_tets = static_cast<int>((vol.array() <= 0).count());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < n_; ++i) mean += x.segment<3>(3 * i);
  r.centroid_offset = (mean / n_).norm();
  return r;
}

}  // namespace unfold::energy
