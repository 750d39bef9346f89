#include "unfold/common/coordinate_range.hpp"

#include <fmt/format.h>

namespace unfold {

std::string unsupported_extent_message(double diagonal) {
  return fmt::format(
      "the bounding-box diagonal is {:.3g}, outside the supported {:g} to {:g} (volumes would leave the range of "
      "doubles): rescale the surface",
      diagonal, kMinSupportedExtent, kMaxSupportedExtent);
}

}  // namespace unfold
