#include "unfold/align/rectilinearity.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>

#include "unfold/common/error.hpp"

namespace unfold::align {
namespace {

constexpr const char* kContext = "rectilinearity";

// Area vectors of the triangles, 3 x m (units^2).
Eigen::Matrix3Xd area_vectors(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  if (V.cols() != 3 || F.cols() != 3) throw Error(kContext, "V must be n x 3 and F m x 3");
  if (!V.allFinite()) throw Error(kContext, "the vertices have non-finite coordinates");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))
    throw Error(kContext, "a face index is out of range");
  Eigen::Matrix3Xd A(3, F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(), c = V.row(F(f, 2)).transpose();
    A.col(f) = 0.5 * (b - a).cross(c - a);
  }
  return A;
}

double objective(const Eigen::Matrix3Xd& A, const Eigen::Matrix3d& R) { return (R * A).cwiseAbs().sum(); }

Eigen::Matrix3d rotation_of(const Eigen::Vector3d& w, const Eigen::Matrix3d& R0) {
  const double angle = w.norm();
  if (angle == 0) return R0;
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() * R0;
}

// Uniform random rotation from three uniforms in [0, 1) (Shoemake 1992), so the starts depend only
// on the seed and std::mt19937's specified output.
Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  auto uniform = [&] { return static_cast<double>(rng()) / 4294967296.0; };
  const double u1 = uniform(), u2 = 2 * M_PI * uniform(), u3 = 2 * M_PI * uniform();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3))
      .normalized()
      .toRotationMatrix();
}

// Nelder-Mead (standard coefficients) on w -> objective(A, exp(w) R0) from w = 0 with a simplex
// of 0.3 rad steps. No library here offers derivative-free minimization; the objective is an
// L1 norm, so gradient methods would need smoothing.
std::pair<Eigen::Matrix3d, double> local_search(const Eigen::Matrix3Xd& A, const Eigen::Matrix3d& R0, int max_evaluations) {
  std::array<Eigen::Vector3d, 4> x;
  std::array<double, 4> fx;
  x[0].setZero();
  for (int k = 0; k < 3; ++k) x[k + 1] = 0.3 * Eigen::Vector3d::Unit(k);
  int evaluations = 0;
  auto f = [&](const Eigen::Vector3d& w) {
    ++evaluations;
    return objective(A, rotation_of(w, R0));
  };
  for (int k = 0; k < 4; ++k) fx[k] = f(x[k]);
  std::array<int, 4> order;
  while (evaluations < max_evaluations) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return fx[a] < fx[b]; });
    const int best = order[0], worst = order[3], second_worst = order[2];
    double spread = 0;
    for (int k = 1; k < 4; ++k) spread = std::max(spread, (x[order[k]] - x[best]).norm());
    if (spread < 1e-9 || fx[worst] - fx[best] <= 1e-15 * std::abs(fx[best])) break;
    const Eigen::Vector3d centroid = (x[order[0]] + x[order[1]] + x[order[2]]) / 3.0;
    const Eigen::Vector3d xr = centroid + (centroid - x[worst]);
    const double fr = f(xr);
    if (fr < fx[best]) {
      const Eigen::Vector3d xe = centroid + 2.0 * (centroid - x[worst]);
      const double fe = f(xe);
      if (fe < fr) x[worst] = xe, fx[worst] = fe;
      else x[worst] = xr, fx[worst] = fr;
    } else if (fr < fx[second_worst]) {
      x[worst] = xr, fx[worst] = fr;
    } else {
      const bool outside = fr < fx[worst];
      const Eigen::Vector3d xc = outside ? centroid + 0.5 * (xr - centroid) : centroid + 0.5 * (x[worst] - centroid);
      const double fc = f(xc);
      if (fc < (outside ? fr : fx[worst])) {
        x[worst] = xc, fx[worst] = fc;
      } else {
        for (int k = 1; k < 4; ++k) {
          x[order[k]] = x[best] + 0.5 * (x[order[k]] - x[best]);
          fx[order[k]] = f(x[order[k]]);
        }
      }
    }
  }
  const int best = static_cast<int>(std::min_element(fx.begin(), fx.end()) - fx.begin());
  return {rotation_of(x[best], R0), fx[best]};
}

}  // namespace

double projected_area_l1(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::Matrix3d& R) {
  return objective(area_vectors(V, F), R);
}

RectilinearFrame rectilinear_frame(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const RectilinearityOptions& options) {
  if (options.starts < 0 || options.max_evaluations_per_start < 5)
    throw Error(kContext, "starts must be >= 0 and max_evaluations_per_start >= 5");
  const Eigen::Matrix3Xd A = area_vectors(V, F);
  RectilinearFrame out;
  out.surface_area = A.colwise().norm().sum();
  if (!(out.surface_area > 0)) throw Error(kContext, "the surface has zero area");
  std::mt19937 rng(options.seed);
  out.projected_area = std::numeric_limits<double>::infinity();
  for (int s = 0; s <= options.starts; ++s) {
    const Eigen::Matrix3d R0 = s == 0 ? Eigen::Matrix3d::Identity() : random_rotation(rng);
    const auto [R, p] = local_search(A, R0, options.max_evaluations_per_start);
    if (p < out.projected_area) out.rotation = R, out.projected_area = p;
  }
  out.rectilinearity = 3.0 * (out.surface_area / out.projected_area - 2.0 / 3.0);
  return out;
}

}  // namespace unfold::align
