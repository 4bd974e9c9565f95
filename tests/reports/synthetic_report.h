// A small synthetic EvalReport for the report-writer tests: two policies (the classical
// controller and a GEAR file), a hover scenario (all in-distribution) and a flip scenario
// with in- and out-of-distribution commands; the first episodes carry trajectories.
#pragma once
#include <cmath>

#include "metrics/task_metrics.h"
#include "reports/eval_report.h"

namespace gear::reports::testing {

inline harness::EpisodeResult synthetic_episode(harness::Task task, int i, bool record) {
  harness::EpisodeResult e;
  e.index = i;
  e.cmd.task = task;
  e.cmd.scalar = task == harness::Task::flip ? 2.0 + 6.0 * (i % 13) / 12.0 : 0.0;
  e.in_distribution = task != harness::Task::flip || (e.cmd.scalar >= 4 && e.cmd.scalar <= 6);
  e.success = (i % 4) != 3;
  e.exit = e.success ? ExitStatus::success : (i % 8 == 3 ? ExitStatus::crash_low : ExitStatus::timeout);
  e.error = task == harness::Task::flip ? 0.5 + 0.1 * (i % 5) : 0.02 * (i % 7);
  e.ret = 100 + i;
  e.steps = 250;
  if (record)
    for (int k = 0; k < 100; ++k) {
      harness::TrajectorySample s;
      const double a = 0.0628 * k;
      s.t_s = 0.01 * k;
      s.p_w = Eigen::Vector3d(0.1 * i + 0.5 * std::sin(a), 0.05 * i, 2.5 - 0.5 * std::cos(a));
      s.p_des_w = Eigen::Vector3d(0.5 * std::sin(a), 0.0, 2.5 - 0.5 * std::cos(a));
      if (task == harness::Task::hover) s.p_des_w = Eigen::Vector3d(1, -1, 3);
      s.v_w = Eigen::Vector3d(std::cos(a), 0, std::sin(a));
      s.q_wb = Eigen::Quaterniond(Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitY()));
      s.omega_b = Eigen::Vector3d(0.1, -5.0 + 0.2 * std::sin(3 * a), 0.0);
      s.omega_des_b = Eigen::Vector3d(0, -5.0, 0);
      s.motor_thrust_n = Eigen::Vector4d(2.0, 2.1, 2.2, 2.3) + Eigen::Vector4d::Constant(0.3 * std::sin(a));
      s.action = Eigen::Vector4d(0.1, 0.0, -0.25, 0.05 * std::sin(a));
      e.trajectory.push_back(s);
    }
  return e;
}

inline TaskRun synthetic_run(harness::Task task, int scenario, int episodes) {
  TaskRun run;
  run.scenario = scenario;
  for (int i = 0; i < episodes; ++i) run.episodes.push_back(synthetic_episode(task, i, i < 3));
  run.metrics = metrics::compute_task_metrics(task, run.episodes);
  run.env_steps = 250LL * episodes;
  run.wall_s = 0.5;
  return run;
}

inline EvalReport synthetic_report(bool two_policies = true) {
  EvalReport r;
  r.scenarios.push_back({"scenarios/smoke/hover.json", std::string(64, 'a'), "smoke-hover",
                         harness::Task::hover, 40, 11, {0, 0}, {0, 0}});
  r.scenarios.push_back({"scenarios/smoke/flip.json", std::string(64, 'b'), "smoke-flip",
                         harness::Task::flip, 52, 12, {2, 8}, {4, 6}});
  PolicyRecord geo{"geometric", "", "geometric", "classical control", {}};
  geo.runs = {synthetic_run(harness::Task::hover, 0, 40), synthetic_run(harness::Task::flip, 1, 52)};
  r.policies.push_back(geo);
  if (two_policies) {
    PolicyRecord gear{"policies/emlp-multihead-film/policy", std::string(64, 'c'),
                      "emlp-multihead-film", "emlp-multihead-film", {}};
    gear.runs = {synthetic_run(harness::Task::hover, 0, 40), synthetic_run(harness::Task::flip, 1, 52)};
    r.policies.push_back(gear);
  }
  r.threads = 2;
  r.build = this_build("abc123");
  r.started_utc = "2026-12-14T01:00:00Z";
  r.command_line = "gear eval --policy geometric";
  for (const auto& p : r.policies)
    for (const auto& run : p.runs) {
      r.env_steps += run.env_steps;
      r.wall_s += run.wall_s;
    }
  return r;
}

}  // namespace gear::reports::testing
