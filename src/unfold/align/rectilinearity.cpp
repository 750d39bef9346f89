#include "unfold/align/rectilinearity.hpp"

#include <Eigen/Geometry>
#include <opencv2/core/optim.hpp>

#include <algorithm>
#include <cmath>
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

// w -> objective(A, exp(w) R0): the rotation vector w about the start R0.
class RotatedProjectedArea : public cv::MinProblemSolver::Function {
 public:
  RotatedProjectedArea(const Eigen::Matrix3Xd& A, const Eigen::Matrix3d& R0) : A_(A), R0_(R0) {}
  int getDims() const override { return 3; }
  double calc(const double* w) const override { return objective(A_, rotation_of(Eigen::Vector3d(w[0], w[1], w[2]), R0_)); }

 private:
  const Eigen::Matrix3Xd& A_;
  Eigen::Matrix3d R0_;
};

// OpenCV's Nelder-Mead (cv::DownhillSolver) from w = 0 with a simplex of 0.3 rad steps: the
// objective is an L1 norm, so gradient methods would need smoothing. It stops after
// max_evaluations, or once the simplex or its function values span less than 1e-9.
std::pair<Eigen::Matrix3d, double> local_search(const Eigen::Matrix3Xd& A, const Eigen::Matrix3d& R0, int max_evaluations) {
  const cv::Ptr<cv::DownhillSolver> solver = cv::DownhillSolver::create(
      cv::makePtr<RotatedProjectedArea>(A, R0), cv::Mat(1, 3, CV_64F, cv::Scalar(0.3)),
      cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, max_evaluations, 1e-9));
  cv::Mat w = cv::Mat::zeros(1, 3, CV_64F);
  const double value = solver->minimize(w);
  return {rotation_of(Eigen::Vector3d(w.at<double>(0), w.at<double>(1), w.at<double>(2)), R0), value};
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
