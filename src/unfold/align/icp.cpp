#include "unfold/align/icp.hpp"

#include <Eigen/LU>

#include <cmath>

#include "unfold/align/rigid_alignment.hpp"
#include "unfold/common/error.hpp"

namespace unfold::align {

IcpResult icp(const Eigen::MatrixXd& V_source, const ClosestPoints& target_tree, const RigidTransform& start,
              const IcpOptions& options) {
  if (V_source.cols() != 3 || V_source.rows() == 0) throw Error("ICP needs a non-empty n x 3 source point set");
  if (!V_source.allFinite()) throw Error("ICP: the source has non-finite coordinates");
  if (!(start.scale > 0.0) || !start.R.allFinite() || !start.t.allFinite()) throw Error("ICP: invalid start transform");
  const Eigen::Index n = V_source.rows();
  // A mirrored start is written R = R' M with M = diag(1, 1, -1) and R' a rotation; ICP solves for
  // R' on the fixed points s * V M (M is symmetric).
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  if (start.R.determinant() < 0) M(2, 2) = -1.0;
  const Eigen::MatrixXd A = (start.scale * V_source) * M;

  const Eigen::MatrixXd& target = target_tree.points();
  Eigen::VectorXi index;
  Eigen::VectorXd d2;
  auto evaluate = [&](const RigidTransform& T, double& mean, double& rms) {
    target_tree.nearest(T.apply(V_source), index, d2);
    mean = d2.array().sqrt().mean();
    rms = std::sqrt(d2.mean());
  };

  IcpResult result;
  RigidTransform current = start;
  double mean = 0.0, rms = 0.0;
  evaluate(current, mean, rms);
  result.transform = current;
  result.mean_distance = mean;
  result.rms_distance = rms;
  Eigen::MatrixXd B(n, 3);
  while (result.iterations < options.max_iterations) {
    if (mean == 0.0) {
      result.converged = true;
      break;
    }
    for (Eigen::Index i = 0; i < n; ++i) B.row(i) = target.row(index[i]);
    Eigen::Matrix3d R;
    Eigen::RowVector3d t;
    best_rigid_transform(A, B, R, t);
    current.R = R * M;
    current.t = t;
    const double previous = mean;
    evaluate(current, mean, rms);
    ++result.iterations;
    if (mean < result.mean_distance) {
      result.transform = current;
      result.mean_distance = mean;
      result.rms_distance = rms;
    }
    if (std::abs(previous - mean) <= options.relative_tolerance * previous) {
      result.converged = true;
      break;
    }
  }
  if (result.iterations == 0 && mean == 0.0) result.converged = true;
  return result;
}

}  // namespace unfold::align
