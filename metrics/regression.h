// CI regression check (SPEC §8): a committed baseline of per-policy, per-task success
// counts on fixed-seed scenarios; a fresh evaluation fails an entry when its success rate
// falls below the baseline's 95 % Wilson lower bound. Baselines are JSON
// (metrics/baseline_json.cpp documents the format; reports/ci_baseline.json is the
// committed one, rewritten by `gear check --update`).
#pragma once
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "metrics/task_metrics.h"

namespace gear::metrics {

struct BaselineEntry {
  std::string policy;  // "geometric" or a policy file path relative to the repository root
  harness::Task task = harness::Task::hover;
  Split split = Split::all;
  int episodes = 0;
  int successes = 0;
};

struct Baseline {
  std::string path;                    // file it was read from (empty when built in memory)
  std::vector<std::string> scenarios;  // scenario files, relative to the repository root
  std::vector<std::string> policies;   // every policy the baseline covers
  // sha256 of each policy file when the baseline was made ("geometric" has none): a check
  // of a file with another hash fails as "a different policy", not as a regression
  std::map<std::string, std::string> sha256;
  std::vector<BaselineEntry> entries;
};

// current results of one policy: (policy key, its rows over all scenarios)
using PolicyMetrics = std::pair<std::string, std::vector<SplitMetrics>>;

struct RegressionVerdict {
  BaselineEntry base;
  bool found = false;     // the current run has this (policy, task, split)
  SplitMetrics current;   // valid when found
  Interval base_ci;       // Wilson interval of the baseline's rate
  bool pass = false;
  std::string message;    // one line for people
};

// one verdict per baseline entry, in baseline order; an entry with no current row fails
std::vector<RegressionVerdict> check_regression(const Baseline& baseline,
                                                const std::vector<PolicyMetrics>& current);

// a baseline recording `current` (every row of every policy) for the given scenarios
Baseline make_baseline(const std::vector<std::string>& scenarios,
                       const std::vector<PolicyMetrics>& current);

// strict JSON load/save; load throws std::runtime_error naming the file, key and value
Baseline load_baseline(const std::string& path);
void save_baseline(const Baseline& baseline, const std::string& path);

}  // namespace gear::metrics
