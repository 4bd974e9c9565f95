#include "harness/command.h"

namespace gear::harness {

Task task_from_string(std::string_view name) {
  for (Task t : kAllTasks)
    if (to_string(t) == name) return t;
  throw std::invalid_argument("unknown task '" + std::string(name) +
                              "' (expected one of: hover, flip, roll, rotate)");
}

}  // namespace gear::harness
