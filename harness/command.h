// The command: which primitive, and its one scalar (paper §II-B: one-hot task + scalar).
#pragma once
#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

namespace gear::harness {

// order of the one-hot vector in observations: [hover, flip, roll, rotate]
enum class Task { hover = 0, flip = 1, roll = 2, rotate = 3 };
inline constexpr int kTaskCount = 4;
inline constexpr std::array<Task, kTaskCount> kAllTasks{Task::hover, Task::flip, Task::roll,
                                                        Task::rotate};

constexpr std::string_view to_string(Task t) {
  switch (t) {
    case Task::hover: return "hover";
    case Task::flip: return "flip";
    case Task::roll: return "roll";
    case Task::rotate: return "rotate";
  }
  return "?";
}
// throws std::invalid_argument listing the valid names
Task task_from_string(std::string_view name);

struct Command {
  Task task = Task::hover;
  // hover: unused (0); flip: loop rate ω (rad/s, > 0); roll: turns N (signed);
  // rotate: tangential speed v (m/s, signed)
  double scalar = 0.0;
};

// the values a command scalar may take in a scenario or a training config: hover [0, 0],
// flip [0.1, 20] rad/s (ω ≤ the rate-command bound), roll [-10, 10] turns, rotate [-10, 10] m/s
// (|N| and |v| generous)
struct ScalarLimits {
  double lo, hi;
};
constexpr ScalarLimits scalar_limits(Task t) {
  switch (t) {
    case Task::hover: return {0, 0};
    case Task::flip: return {0.1, 20};
    case Task::roll: return {-10, 10};
    case Task::rotate: return {-10, 10};
  }
  return {0, 0};
}

}  // namespace gear::harness
