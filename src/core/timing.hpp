// Milliseconds per stage, as the per-frame records report them.
#pragma once

#include <chrono>

namespace vitruvian {

/// Milliseconds from t0 to now on the steady clock.
inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace vitruvian
