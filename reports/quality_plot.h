// The time-to-quality figure of `gear quality` (cli/cmd_quality.cpp): mean success rate
// on a scenario set against training wall seconds, one line per training run.
#pragma once
#include <string>
#include <vector>

namespace gear::reports {

struct QualityCurve {
  std::string label;
  std::vector<double> wall_s, mean_success;  // per snapshot, in training order
};

// PNG at path; throws std::runtime_error naming it when it cannot be written
void write_quality_plot(const std::vector<QualityCurve>& curves, const std::string& path);

}  // namespace gear::reports
