#include "unfold/common/coordinate_range.hpp"

#include <fmt/format.h>

namespace unfold {

double finite_bounding_box_diagonal(const Eigen::MatrixXd& V) {
  Eigen::RowVector3d lo = Eigen::RowVector3d::Zero(), hi = lo;
  bool have_box = false;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (V.row(i).allFinite()) {
      const Eigen::RowVector3d p = V.row(i);
      lo = have_box ? Eigen::RowVector3d(lo.cwiseMin(p)) : p;
      hi = have_box ? Eigen::RowVector3d(hi.cwiseMax(p)) : p;
      have_box = true;
    }
  return (hi - lo).stableNorm();  // stable: a 1e-200 box must not read as 0
}

std::string unsupported_extent_message(double diagonal) {
  // No scale brings a point back to a surface.
  if (diagonal == 0) return "every vertex is at the same point (the bounding-box diagonal is 0): there is no surface";
  return fmt::format(
      "the bounding-box diagonal is {:.3g}, outside the supported {:g} to {:g} (volumes would leave the range of "
      "doubles): rescale the surface",
      diagonal, kMinSupportedExtent, kMaxSupportedExtent);
}

}  // namespace unfold
