#include "unfold/align/correspondence.hpp"

#include "unfold/common/error.hpp"

namespace unfold::align {

Eigen::VectorXi correspond_closest_points(const Eigen::MatrixXd& V_source_aligned, const ClosestPoints& target_tree) {
  if (V_source_aligned.cols() != 3 && V_source_aligned.rows() > 0)
    throw Error("correspondence: source vertices must be n x 3");
  if (!V_source_aligned.allFinite()) throw Error("correspondence: the source has non-finite coordinates");
  return target_tree.nearest(V_source_aligned).indices;
}

Eigen::VectorXi correspond_closest_points(const Eigen::MatrixXd& V_source_aligned, const Eigen::MatrixXd& V_target) {
  return correspond_closest_points(V_source_aligned, ClosestPoints(V_target));
}

}  // namespace unfold::align
