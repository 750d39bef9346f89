#pragma once
// Wall-clock timing of stages, for reports and logs.
#include <chrono>

namespace unfold {

/// Seconds (steady clock) elapsed since t0.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace unfold
