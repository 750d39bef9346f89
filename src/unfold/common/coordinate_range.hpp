#pragma once
// The sizes of shape the pipeline computes with. Tet volumes are cubes of lengths and the
// solver's curvatures their squares' inverses, so a shape far smaller or larger than these
// bounds leaves doubles' range (a 1e-100 shape's face areas underflow to 0; TetGen fails on a
// 1e200 one) long before its own coordinates do.
#include <Eigen/Core>
#include <string>

namespace unfold {

/// Smallest and largest bounding-box diagonal (in the input's units) a surface to unfold may have.
inline constexpr double kMinSupportedExtent = 1e-40;
inline constexpr double kMaxSupportedExtent = 1e40;

/// True when a bounding-box diagonal lies in [kMinSupportedExtent, kMaxSupportedExtent] (false for NaN).
inline bool extent_is_supported(double diagonal) {
  return diagonal >= kMinSupportedExtent && diagonal <= kMaxSupportedExtent;
}

/// The diagonal of the bounding box of V's rows (n x 3) with finite coordinates, in V's units; 0
/// when none is finite. Computed without overflow or underflow (a 1e-200 box is not 0).
double finite_bounding_box_diagonal(const Eigen::MatrixXd& V);

/// The error text for an unsupported diagonal: "the bounding-box diagonal is D, outside the
/// supported ... : rescale the surface", or for 0 (one point, which no scale mends) "every
/// vertex is at the same point ...".
std::string unsupported_extent_message(double diagonal);

}  // namespace unfold
