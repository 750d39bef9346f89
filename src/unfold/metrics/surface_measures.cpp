#include "unfold/metrics/surface_measures.hpp"

#include <algorithm>
#include <cmath>
#include <Eigen/Geometry>

#include <fmt/format.h>

#include "unfold/align/rigid_alignment.hpp"
#include "unfold/common/error.hpp"
#include "unfold/geodesic/edge_graph_distance.hpp"

namespace unfold::metrics {

double surface_area(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  if (F.rows() > 0 && (F.cols() != 3 || V.cols() != 3 || F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))
    throw Error(fmt::format("surface area: F must be m x 3 with indices in [0, {}) and V n x 3", V.rows()));
  double area = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

double stretch_percent(const Eigen::MatrixXd& V_original, const Eigen::MatrixXd& V_canonical,
                       const Eigen::MatrixXi& F) {
  const double g0 = geodesic::edge_graph_diameter(V_original, F);
  const double g1 = geodesic::edge_graph_diameter(V_canonical, F);
  return g0 > 0 ? 100.0 * (g1 - g0) / g0 : 0.0;
}

double pose_distance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXi& F,
                     bool allow_reflections) {
  double rms = align::aligned_rms_distance(A, B);
  if (allow_reflections) {
    Eigen::MatrixXd mirrored = B;  // any improper alignment is this mirror plus a proper one
    mirrored.col(2) = -mirrored.col(2);
    rms = std::min(rms, align::aligned_rms_distance(A, mirrored));
  }
  const double area = surface_area(A, F);
  if (!(area > 0)) throw Error("pose distance: the surface has no area (no faces, or all degenerate)");
  return rms / std::sqrt(area);
}

}  // namespace unfold::metrics
