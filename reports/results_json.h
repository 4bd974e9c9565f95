// results.json: the machine-readable evaluation result (SPEC §8). Layout:
//   format "gear-results", version 1;
//   policy, policy_sha256, variant: the evaluated policy (null when several were);
//   policies: [{policy, policy_sha256, variant, label, env_steps, wall_s, env_steps_per_s}];
//   scenarios: [{path, sha256, name, task, episodes, seed, cmd [lo, hi], train [lo, hi]}];
//   seed, episodes: the command-line overrides (null when the scenarios' own were used);
//   threads (per rank), ranks (MPI), git_rev, build {git_rev, compiler, build_type, simd, cpu,
//   libc}, started_utc, command_line, env_steps, wall_s, env_steps_per_s;
//   results: one object per policy × task × split: policy, variant, label, scenario, task,
//   split, episodes, successes, success_rate (fraction), success_ci [lo, hi], scd,
//   error_mean, error_name, return_mean, steps_mean, exits {status: count}.
#pragma once
#include <nlohmann/json.hpp>

#include "reports/eval_report.h"

namespace gear::reports {

nlohmann::json results_json(const EvalReport& report);

// one results[] row
nlohmann::json split_metrics_json(const metrics::SplitMetrics& m);

// a BuildInfo as the object results.json and training runs' config.json record
nlohmann::json build_json(const BuildInfo& b);

}  // namespace gear::reports
