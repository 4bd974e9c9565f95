// Why an episode ended. Every episode ends with one of these, never a bare bool.
#pragma once
#include <string_view>

namespace gear {

enum class ExitStatus {
  running,    // not ended
  success,    // task's success criterion decided at the end (harness)
  timeout,    // horizon reached, task criterion not met (harness)
  crash_low,  // below the safety altitude (physics)
  nan,        // non-finite state (physics)
  spin_out,   // |omega| beyond the sanity bound (physics)
};
inline constexpr int kExitStatusCount = 6;

constexpr std::string_view to_string(ExitStatus s) {
  switch (s) {
    case ExitStatus::running: return "running";
    case ExitStatus::success: return "success";
    case ExitStatus::timeout: return "timeout";
    case ExitStatus::crash_low: return "crash_low";
    case ExitStatus::nan: return "nan";
    case ExitStatus::spin_out: return "spin_out";
  }
  return "?";
}

}  // namespace gear
