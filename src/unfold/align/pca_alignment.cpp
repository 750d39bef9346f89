#include "unfold/align/pca_alignment.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>

#include "unfold/common/error.hpp"

namespace unfold::align {
namespace {

void check_points(const Eigen::MatrixXd& V, const char* what) {
  if (V.cols() != 3 || V.rows() == 0) throw Error(std::string(what) + " must be a non-empty n x 3 point set");
  if (!V.allFinite()) throw Error(std::string(what) + " has non-finite coordinates");
}

// Frame from a centroid and a covariance matrix.
PrincipalFrame frame_from_covariance(const Eigen::RowVector3d& centre, const Eigen::Matrix3d& covariance) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  PrincipalFrame f;
  f.centre = centre;
  // Eigen sorts ascending; the frame lists decreasing variance.
  for (int k = 0; k < 3; ++k) {
    f.axes.col(k) = eig.eigenvectors().col(2 - k);
    f.variances[k] = std::max(0.0, eig.eigenvalues()[2 - k]);
  }
  if (f.axes.determinant() < 0) f.axes.col(2) *= -1.0;
  return f;
}

}  // namespace

PrincipalFrame principal_frame(const Eigen::MatrixXd& V) {
  check_points(V, "PCA points");
  const Eigen::RowVector3d c = V.colwise().mean();
  const Eigen::MatrixXd X = V.rowwise() - c;
  return frame_from_covariance(c, (X.transpose() * X) / static_cast<double>(V.rows()));
}

PrincipalFrame principal_frame(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  check_points(V, "PCA points");
  if (F.rows() > 0 && (F.cols() != 3 || F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))
    throw Error("PCA: faces must be m x 3 with indices into the vertices");
  // Work relative to the vertex mean for numerical accuracy far from the origin.
  const Eigen::RowVector3d o = V.colwise().mean();
  double area = 0.0;
  Eigen::RowVector3d first = Eigen::RowVector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d a = V.row(F(f, 0)) - o, b = V.row(F(f, 1)) - o, c = V.row(F(f, 2)) - o;
    const double A = 0.5 * (b - a).cross(c - a).norm();
    if (!(A > 0.0)) continue;
    const Eigen::RowVector3d s = a + b + c;
    area += A;
    first += (A / 3.0) * s;
    // Integral of x x^T over the triangle: A/12 (a a^T + b b^T + c c^T + s s^T).
    second += (A / 12.0) * (a.transpose() * a + b.transpose() * b + c.transpose() * c + s.transpose() * s);
  }
  if (!(area > 0.0)) return principal_frame(V);
  const Eigen::RowVector3d mean = first / area;
  const Eigen::Matrix3d covariance = second / area - mean.transpose() * mean;
  return frame_from_covariance(mean + o, covariance);
}

std::vector<RigidTransform> pca_hypotheses(const PrincipalFrame& source, const PrincipalFrame& target,
                                           const PcaOptions& options) {
  double scale = 1.0;
  if (options.normalize_scale) {
    const double vs = source.variances.sum(), vt = target.variances.sum();
    if (!(vs > 0.0) || !(vt > 0.0)) throw Error("PCA scale normalization needs shapes of non-zero extent");
    scale = std::sqrt(vt / vs);
  }
  std::vector<RigidTransform> proper, mirrored;
  std::array<int, 3> perm = {0, 1, 2};
  do {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
      for (int k = 0; k < 3; ++k) P(perm[k], k) = (signs >> k) & 1 ? -1.0 : 1.0;
      RigidTransform T;
      T.R = target.axes * P * source.axes.transpose();
      T.scale = scale;
      T.t = target.centre - scale * source.centre * T.R.transpose();
      (P.determinant() > 0 ? proper : mirrored).push_back(T);
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  if (options.allow_reflections) proper.insert(proper.end(), mirrored.begin(), mirrored.end());
  return proper;
}

double mean_closest_distance(const Eigen::MatrixXd& V_source, const ClosestPoints& target_tree, const RigidTransform& T) {
  const NearestPoints n = target_tree.nearest(T.apply(V_source));
  return n.squared_distances.array().sqrt().mean();
}

double symmetric_mean_distance(const ClosestPoints& source_tree, const ClosestPoints& target_tree,
                               const RigidTransform& T) {
  const double forward = mean_closest_distance(source_tree.points(), target_tree, T);
  // d(t_j, T S) = s * d(T^-1 t_j, S).
  const double backward = T.scale * mean_closest_distance(target_tree.points(), source_tree, T.inverse());
  return 0.5 * (forward + backward);
}

namespace {

PcaAlignment pca_align_frames(const Eigen::MatrixXd& V_source, const Eigen::MatrixXd& V_target,
                              const PrincipalFrame& fs, const PrincipalFrame& ft, const PcaOptions& options) {
  const ClosestPoints source_tree(V_source), target_tree(V_target);
  const std::vector<RigidTransform> hypotheses = pca_hypotheses(fs, ft, options);
  PcaAlignment best;
  best.scores.resize(hypotheses.size());
  for (size_t h = 0; h < hypotheses.size(); ++h) {
    best.scores[h] = symmetric_mean_distance(source_tree, target_tree, hypotheses[h]);
    if (h == 0 || best.scores[h] < best.symmetric_mean_distance) {
      best.hypothesis = static_cast<int>(h);
      best.symmetric_mean_distance = best.scores[h];
      best.transform = hypotheses[h];
    }
  }
  return best;
}

}  // namespace

PcaAlignment pca_align(const Eigen::MatrixXd& V_source, const Eigen::MatrixXd& V_target, const PcaOptions& options) {
  return pca_align_frames(V_source, V_target, principal_frame(V_source), principal_frame(V_target), options);
}

PcaAlignment pca_align(const Eigen::MatrixXd& V_source, const Eigen::MatrixXi& F_source, const Eigen::MatrixXd& V_target,
                       const Eigen::MatrixXi& F_target, const PcaOptions& options) {
  return pca_align_frames(V_source, V_target, principal_frame(V_source, F_source), principal_frame(V_target, F_target),
                          options);
}

}  // namespace unfold::align
