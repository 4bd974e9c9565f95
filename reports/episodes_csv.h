// episodes.csv: one row per evaluated episode (every policy × scenario × episode), with
// the command, the episode's drone and air (harness::EpisodeConditions), and what
// happened. For pulling out "the episodes where the drone was 25 % heavier" or plotting
// success against any factor; results.csv holds the aggregates.
#pragma once
#include <string>

#include "reports/eval_report.h"

namespace gear::reports {

// header + rows, RFC 4180 quoting where a field needs it; rows in policy, scenario,
// episode order
std::string episodes_csv(const EvalReport& report);

}  // namespace gear::reports
