// results.json writer.
#include "reports/results_json.h"

#include <string>

#include "reports/staged_dir.h"

namespace gear::reports {

using nlohmann::json;

nlohmann::json split_metrics_json(const metrics::SplitMetrics& m) {
  json exits = json::object();
  for (int s = 0; s < kExitStatusCount; ++s)
    if (static_cast<ExitStatus>(s) != ExitStatus::running || m.exit_counts[s] > 0)
      exits[std::string(to_string(static_cast<ExitStatus>(s)))] = m.exit_counts[s];
  return {{"task", std::string(harness::to_string(m.task))},
          {"split", std::string(metrics::to_string(m.split))},
          {"episodes", m.episodes},
          {"successes", m.successes},
          {"success_rate", m.success_rate},
          {"success_ci", {m.success_ci.lo, m.success_ci.hi}},
          {"scd", m.scd},
          {"error_mean", m.error_mean},
          {"error_name", std::string(metrics::primary_error_name(m.task))},
          {"return_mean", m.return_mean},
          {"steps_mean", m.steps_mean},
          {"exits", exits}};
}

nlohmann::json results_json(const EvalReport& r) {
  json j;
  j["format"] = kResultsFormat;
  j["version"] = 1;
  if (r.policies.size() == 1) {
    const PolicyRecord& p = r.policies[0];
    j["policy"] = p.policy;
    j["policy_sha256"] = p.policy_sha256.empty() ? json(nullptr) : json(p.policy_sha256);
    j["variant"] = p.variant;
  } else {
    j["policy"] = nullptr;
    j["policy_sha256"] = nullptr;
    j["variant"] = nullptr;
  }
  j["policies"] = json::array();
  for (const auto& p : r.policies) {
    long long steps = 0;
    double wall = 0;
    for (const auto& run : p.runs) {
      steps += run.env_steps;
      wall += run.wall_s;
    }
    j["policies"].push_back(
        {{"policy", p.policy},
         {"policy_sha256", p.policy_sha256.empty() ? json(nullptr) : json(p.policy_sha256)},
         {"variant", p.variant},
         {"label", p.label},
         {"env_steps", steps},
         {"wall_s", wall},
         {"env_steps_per_s", wall > 0 ? steps / wall : 0.0}});
  }
  j["scenarios"] = json::array();
  for (const auto& s : r.scenarios)
    j["scenarios"].push_back({{"path", s.path},
                              {"sha256", s.sha256},
                              {"name", s.name},
                              {"task", std::string(harness::to_string(s.task))},
                              {"episodes", s.episodes},
                              {"seed", s.seed},
                              {"cmd", {s.cmd.lo, s.cmd.hi}},
                              {"train", {s.train.lo, s.train.hi}}});
  j["seed"] = r.seed ? json(*r.seed) : json(nullptr);
  j["episodes"] = r.episodes ? json(*r.episodes) : json(nullptr);
  j["threads"] = r.threads;
  j["ranks"] = r.ranks;
  j["git_rev"] = r.build.git_rev;
  j["build"] = build_json(r.build);
  j["started_utc"] = r.started_utc;
  j["command_line"] = r.command_line;
  j["env_steps"] = r.env_steps;
  j["wall_s"] = r.wall_s;
  j["env_steps_per_s"] = r.wall_s > 0 ? r.env_steps / r.wall_s : 0.0;

  j["results"] = json::array();
  for (const auto& p : r.policies)
    for (const auto& run : p.runs)
      for (const auto& m : run.metrics) {
        json row = split_metrics_json(m);
        row["policy"] = p.policy;
        row["variant"] = p.variant;
        row["label"] = p.label;
        row["scenario"] = r.scenarios.at(run.scenario).name;
        j["results"].push_back(std::move(row));
      }
  return j;
}

nlohmann::json build_json(const BuildInfo& b) {
  return {{"git_rev", b.git_rev}, {"compiler", b.compiler}, {"build_type", b.build_type},
          {"simd", b.simd},       {"cpu", b.cpu},           {"libc", b.libc}};
}

}  // namespace gear::reports
