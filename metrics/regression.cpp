// Baseline comparison for the CI regression check.
#include "metrics/regression.h"

#include <cstdio>

namespace gear::metrics {

std::vector<RegressionVerdict> check_regression(const Baseline& baseline,
                                                const std::vector<PolicyMetrics>& current) {
  std::vector<RegressionVerdict> out;
  for (const auto& b : baseline.entries) {
    RegressionVerdict v;
    v.base = b;
    v.base_ci = wilson_interval(b.successes, b.episodes);
    for (const auto& [policy, rows] : current) {
      if (policy != b.policy) continue;
      for (const auto& m : rows)
        if (m.task == b.task && m.split == b.split) {
          v.found = true;
          v.current = m;
        }
    }
    const double base_rate = b.episodes > 0 ? double(b.successes) / b.episodes : 0.0;
    char line[256];
    const std::string what = b.policy + " " + std::string(harness::to_string(b.task)) + "/" +
                             std::string(to_string(b.split));
    if (!v.found) {
      v.pass = false;
      v.message = what + ": no result in this run (baseline " +
                  std::to_string(b.successes) + "/" + std::to_string(b.episodes) + ")";
    } else {
      // below the baseline's Wilson lower bound = worse than sampling noise explains
      v.pass = v.current.success_rate >= v.base_ci.lo;
      std::snprintf(line, sizeof line,
                    ": %s success %.2f %% (%d/%d), baseline %.2f %% (%d/%d), floor %.2f %%",
                    v.pass ? "ok" : "REGRESSION", 100 * v.current.success_rate,
                    v.current.successes, v.current.episodes, 100 * base_rate, b.successes,
                    b.episodes, 100 * v.base_ci.lo);
      v.message = what + line;
      if (v.current.episodes != b.episodes)
        v.message += " [episode count differs from the baseline]";
    }
    out.push_back(std::move(v));
  }
  return out;
}

Baseline make_baseline(const std::vector<std::string>& scenarios,
                       const std::vector<PolicyMetrics>& current) {
  Baseline b;
  b.scenarios = scenarios;
  for (const auto& [policy, rows] : current) {
    b.policies.push_back(policy);
    for (const auto& m : rows) b.entries.push_back({policy, m.task, m.split, m.episodes, m.successes});
  }
  return b;
}

}  // namespace gear::metrics
