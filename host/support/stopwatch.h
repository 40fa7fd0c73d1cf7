// Wall time of a stretch of work, for the time_ms fields of the reports.
#pragma once

#include <chrono>

namespace sss {

// Milliseconds on the steady clock since `since`.
inline double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace sss
