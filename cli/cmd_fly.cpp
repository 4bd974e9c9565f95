// gear fly: fly a maneuver sequence (scenarios/sequences/*.json) with the geometric
// controller or a trained policy, N repetitions, and write into --out:
//   trajectory.csv        flight logs of the recorded repetitions (--record, default 10;
//                         harness/sequence_log.h columns, `repetition` tells them apart)
//   outcome.json          per-repetition and per-step outcomes, overall success rate
//                         with its 95 % Wilson interval, inputs and their hashes
//   fly_projections.png, fly_timeseries.png   (reports/fly_plots.h)
// Every input is validated before the first step flies, so bad input leaves --out alone.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/commands.h"
#include "cli/text_file.h"
#include "harness/geometric_controller.h"
#include "harness/sequence.h"
#include "harness/sequence_log.h"
#include "harness/sequence_run.h"
#include "harness/sha256.h"
#include "metrics/wilson.h"
#include "policies/agent.h"
#include "reports/fly_plots.h"
#include "reports/staged_dir.h"

namespace gear::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct FlyArgs {
  std::string policy, sequence, out, manual_times;
  int episodes = 1, threads = 0, record = 10;
  bool randomize = false, manual_stdin = false, plots = true;
  std::optional<std::uint64_t> seed;
};

json num_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

std::string trigger_text(const harness::Trigger& t) {
  switch (t.kind) {
    case harness::TriggerKind::start:
      return "start";
    case harness::TriggerKind::after_previous:
      return "after_previous";
    case harness::TriggerKind::manual:
      return "manual";
    case harness::TriggerKind::at_time: {
      char buf[64];
      std::snprintf(buf, sizeof buf, "at_time %.3g s since %s", t.at_s,
                    t.since == harness::TimeBase::start ? "start" : "previous");
      return buf;
    }
  }
  return "?";
}

void run_fly(const FlyArgs& a) {
  require_file("--sequence", a.sequence);
  if (!a.manual_times.empty()) require_file("--manual-times", a.manual_times);
  if (a.episodes > 1 && !a.randomize) {
    throw std::runtime_error("--episodes " + std::to_string(a.episodes) +
                             " without --randomize would fly the same flight (same start, same drone) " +
                             std::to_string(a.episodes) + " times: add --randomize, or fly one");
  }
  // inputs first: sequence, manual events, policy, output location
  harness::Sequence seq;
  try {
    seq = harness::load_sequence(a.sequence);
  } catch (const harness::SequenceError& e) {
    throw std::runtime_error(e.what());
  }
  bool has_manual = false;
  for (const auto& st : seq.steps) has_manual |= st.trigger.kind == harness::TriggerKind::manual;
  harness::FlyOptions opt;
  opt.episodes = a.episodes;
  opt.randomize = a.randomize;
  opt.seed = a.seed ? *a.seed : seq.seed;
  opt.threads = a.threads;
  opt.record_episodes = std::max(1, std::min(a.record, a.episodes));
  if (!a.manual_times.empty()) {
    opt.manual_times = harness::load_manual_times(a.manual_times);
  } else if (has_manual) {
    if (!a.manual_stdin)
      throw std::runtime_error(a.sequence +
                               " has manual triggers: give --manual-times FILE (timestamps) or "
                               "--manual-stdin (press Enter to switch, one repetition)");
    opt.manual_stdin = true;
  }
  if (a.episodes < 1) throw std::runtime_error("--episodes must be ≥ 1");
  if (a.manual_stdin && a.episodes != 1)
    throw std::runtime_error("--manual-stdin flies one repetition in real time: --episodes 1");

  std::unique_ptr<harness::Policy> policy;
  std::string policy_sha, variant;
  if (a.policy == "geometric") {
    policy = std::make_unique<harness::GeometricController>(physics::preset(seq.preset),
                                                            seq.task_params);
    variant = "geometric";
  } else {
    if (!fs::is_regular_file(a.policy))
      throw std::runtime_error("--policy " + a.policy +
                               ": no such policy file (expected 'geometric' or a file written "
                               "by gear train)");
    std::unique_ptr<policies::Agent> agent;
    try {
      agent = policies::load_agent(a.policy);
    } catch (const std::exception& e) {
      throw std::runtime_error("--policy " + a.policy + ": cannot load agent: " + e.what());
    }
    policy_sha = harness::sha256_file(a.policy);
    variant = agent->variant();
    policy = agent->as_policy();
  }
  reports::check_replaceable(a.out, "outcome.json", reports::kFlyFormat, "an earlier gear fly output");
  reports::check_inputs_outside(a.out, {a.sequence, a.manual_times, a.policy});

  if (opt.manual_stdin)
    std::fprintf(stderr, "gear fly: flying %s in real time; press Enter for each manual step\n",
                 seq.name.c_str());
  const harness::FlyResult res = harness::fly_sequence(seq, *policy, opt);

  // aggregate
  const int n = int(res.episodes.size());
  int successes = 0;
  std::map<std::string, int> exits;
  for (const auto& e : res.episodes) {
    successes += e.success ? 1 : 0;
    ++exits[std::string(to_string(e.exit))];
  }
  const metrics::Interval ci = metrics::wilson_interval(successes, n);
  json steps = json::array();
  for (int k = 0; k < int(seq.steps.size()); ++k) {
    const auto& st = seq.steps[k];
    int reached = 0, done = 0, criterion = 0;
    double sum_err = 0, sum_dur = 0, sum_done = 0;
    int n_err = 0, n_dur = 0;
    for (const auto& e : res.episodes) {
      const auto& r = e.steps[k];
      if (!r.reached) continue;
      ++reached;
      if (r.done) {
        ++done;
        sum_done += r.time_to_done_s;
      }
      criterion += r.criterion ? 1 : 0;
      if (std::isfinite(r.error)) sum_err += r.error, ++n_err;
      if (std::isfinite(r.t_end_s)) sum_dur += r.t_end_s - r.t_start_s, ++n_dur;
    }
    const bool has_completion = st.cmd.task != harness::Task::rotate;
    steps.push_back({{"index", k},
                     {"name", st.name},
                     {"task", std::string(to_string(st.cmd.task))},
                     {"scalar", st.cmd.scalar},
                     {"trigger", trigger_text(st.trigger)},
                     {"reached_rate", double(reached) / n},
                     {"done_rate", has_completion ? json(reached ? double(done) / reached : 0.0)
                                                  : json(nullptr)},
                     {"mean_time_to_done_s", done ? json(sum_done / done) : json(nullptr)},
                     {"mean_duration_s", n_dur ? json(sum_dur / n_dur) : json(nullptr)},
                     {"criterion_rate", reached ? double(criterion) / reached : 0.0},
                     {"error_name", std::string(harness::error_name(st.cmd.task))},
                     {"mean_error", n_err ? json(sum_err / n_err) : json(nullptr)}});
  }
  json episodes = json::array();
  for (const auto& e : res.episodes) {
    json es = json::array();
    for (const auto& r : e.steps)
      es.push_back({{"reached", r.reached},
                    {"t_start_s", num_or_null(r.t_start_s)},
                    {"t_end_s", num_or_null(r.t_end_s)},
                    {"done", r.done},
                    {"time_to_done_s", num_or_null(r.time_to_done_s)},
                    {"error", num_or_null(r.error)},
                    {"criterion", r.criterion}});
    episodes.push_back({{"index", e.index},
                        {"success", e.success},
                        {"exit", std::string(to_string(e.exit))},
                        {"phase", harness::to_string(e.phase)},
                        {"last_step", e.last_step},
                        {"t_end_s", e.t_end_s},
                        {"reason", e.reason},
                        {"steps", es}});
  }
  const json out = {{"format", reports::kFlyFormat},
                    {"sequence", {{"path", seq.path}, {"sha256", seq.sha256}, {"name", seq.name}}},
                    {"policy", a.policy},
                    {"policy_sha256", policy_sha},
                    {"variant", variant},
                    {"episodes", n},
                    {"randomize", a.randomize},
                    {"seed", opt.seed},
                    {"manual", has_manual ? (opt.manual_stdin ? "stdin" : a.manual_times) : ""},
                    {"success_rate", double(successes) / n},
                    {"success_ci", {ci.lo, ci.hi}},
                    {"successes", successes},
                    {"exit_counts", exits},
                    {"steps", steps},
                    {"results", episodes},
                    {"env_steps", res.env_steps},
                    {"wall_s", res.wall_s},
                    {"git_rev", git_rev()}};

  // a flight that ends at its first step (a policy that diverges at once) has no log to
  // draw: the outcome is still written, the plots are left out with a note
  const bool drawable = std::any_of(res.episodes.begin(), res.episodes.end(),
                                    [](const auto& e) { return e.log.size() >= 2; });
  if (a.plots && !drawable)
    std::cerr << "gear: note: no recorded repetition lasted two samples (exits in outcome.json): no plots\n";

  // outputs, all or nothing (reports/staged_dir.h)
  reports::write_staged(a.out, [&](const fs::path& dir) {
    {
      std::ofstream f(dir / "trajectory.csv");
      std::vector<std::vector<harness::FlightSample>> logs;  // every recorded repetition
      for (const auto& e : res.episodes)
        if (!e.log.empty()) logs.push_back(e.log);
      harness::write_flight_csv(f, logs);
      if (!f) throw std::runtime_error("cannot write " + (dir / "trajectory.csv").string());
    }
    {
      std::ofstream f(dir / "outcome.json");
      f << out.dump(2) << "\n";
      if (!f) throw std::runtime_error("cannot write " + (dir / "outcome.json").string());
    }
    if (a.plots && drawable) reports::write_fly_plots(seq, res.episodes, dir.string());
  });

  // summary
  std::printf("%s with %s: %d/%d repetitions succeeded (%.1f %%, 95 %% CI [%.1f, %.1f] %%)%s\n",
              seq.name.c_str(), variant.c_str(), successes, n, 100.0 * successes / n, 100.0 * ci.lo,
              100.0 * ci.hi, a.randomize ? ", randomised" : "");
  for (const auto& s : steps) {
    std::printf("  step %d %-14s %-7s %-36s reached %5.1f %%", s["index"].get<int>(),
                s["name"].get<std::string>().c_str(), s["task"].get<std::string>().c_str(),
                s["trigger"].get<std::string>().c_str(), 100 * s["reached_rate"].get<double>());
    if (!s["done_rate"].is_null())
      std::printf("  done %5.1f %%", 100 * s["done_rate"].get<double>());
    if (!s["mean_error"].is_null())
      std::printf("  %s %.3f", s["error_name"].get<std::string>().c_str(),
                  s["mean_error"].get<double>());
    std::printf("\n");
  }
  std::string exit_line;
  for (const auto& [k, v] : exits) exit_line += " " + k + "=" + std::to_string(v);
  std::printf("  exits:%s\n", exit_line.c_str());
  if (!res.episodes.front().success)
    std::printf("  repetition 0: %s\n", res.episodes.front().reason.c_str());
  std::printf("  %lld env-steps in %.2f s; wrote %s\n", res.env_steps, res.wall_s, a.out.c_str());
  std::cout << json({{"sequence", seq.name},
                     {"policy", variant},
                     {"episodes", n},
                     {"success_rate", double(successes) / n},
                     {"success_ci", {ci.lo, ci.hi}}})
                   .dump()
            << std::endl;
}

}  // namespace

void add_fly(CLI::App& app) {
  auto args = std::make_shared<FlyArgs>();
  auto* cmd = app.add_subcommand("fly", "fly a maneuver sequence (composed primitives)");
  cmd->add_option("--policy", args->policy, "'geometric' or a policy file from gear train")
      ->required();
  cmd->add_option("--sequence", args->sequence, "sequence JSON (scenarios/sequences/)")
      ->required();
  cmd->add_option("--episodes", args->episodes, "repetitions")->capture_default_str()->check(CLI::Range(1, 1000000));
  cmd->add_flag("--randomize", args->randomize,
                "perturb each repetition's start and randomise its drone (the sequence's "
                "'randomize' block)");
  cmd->add_option("--seed", args->seed, "overrides the sequence's seed, in [0, 9.2e18]")->check(CLI::Range(0.0, 9.2e18));
  cmd->add_option("--threads", args->threads, "worker threads (0: all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--record", args->record, "repetitions whose flight log is kept for the plots")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--manual-times", args->manual_times,
                  "manual trigger timestamps (s since start, one per line)");
  cmd->add_flag("--manual-stdin", args->manual_stdin,
                "manual triggers from Enter on stdin (one repetition, real time)")
      ->excludes("--manual-times");
  cmd->add_flag_callback("--no-plots", [args] { args->plots = false; }, "skip the PNG figures");
  cmd->add_option("--out", args->out, "output directory")->required()->check(kNonEmpty);
  cmd->callback([args] { run_fly(*args); });
}

}  // namespace gear::cli
