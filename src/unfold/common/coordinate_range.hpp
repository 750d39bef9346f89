#pragma once
// The sizes of shape the pipeline computes with. Tet volumes are cubes of lengths and the
// solver's curvatures their squares' inverses, so a shape far smaller or larger than these
// bounds leaves doubles' range (a 1e-100 shape's face areas underflow to 0; TetGen fails on a
// 1e200 one) long before its own coordinates do.
#include <string>

namespace unfold {

/// Smallest and largest bounding-box diagonal (in the input's units) a surface to unfold may have.
inline constexpr double kMinSupportedExtent = 1e-40;
inline constexpr double kMaxSupportedExtent = 1e40;

/// True when a bounding-box diagonal lies in [kMinSupportedExtent, kMaxSupportedExtent] (false for NaN).
inline bool extent_is_supported(double diagonal) {
  return diagonal >= kMinSupportedExtent && diagonal <= kMaxSupportedExtent;
}

/// The error text for an unsupported diagonal: "the bounding-box diagonal is D, outside the
/// supported ... : rescale the surface".
std::string unsupported_extent_message(double diagonal);

}  // namespace unfold
