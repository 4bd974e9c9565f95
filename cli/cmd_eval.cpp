// gear eval: evaluate one or more policies on scenario files and write a report
// (results.json, results.csv, episodes.csv, summary.md, plots) into --out, all or nothing.
// gear check: the CI regression check (SPEC §8) — evaluates the baseline's policies (and
// every shipped policies/*/policy) on the baseline's fixed-seed scenarios and fails when
// a success rate falls below the committed baseline's Wilson lower bound.
//
// Every input (scenarios, policy files, the output directory) is validated before the
// first episode runs, so bad input costs seconds and leaves --out untouched.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.h"
#include "cli/eval_run.h"
#include "harness/geometric_controller.h"
#include "harness/runner.h"
#include "harness/scenario.h"
#include "harness/sha256.h"
#include "metrics/regression.h"
#include "comm/comm.h"
#include "deploy/c_policy.h"
#include "harness/episode_codec.h"
#include "metrics/task_metrics.h"
#include "policies/agent.h"
#include "reports/eval_report.h"
#include "reports/paper_table.h"
#include "reports/report_writer.h"
#include "reports/staged_dir.h"
#include "reports/results_json.h"

namespace gear::cli {
namespace {

namespace fs = std::filesystem;
constexpr const char* kGeometric = "geometric";

// a policy ready to fly: the built-in controller (built per scenario, it needs the task
// constants) or a saved agent
struct LoadedPolicy {
  reports::PolicyRecord record;
  std::unique_ptr<harness::Policy> agent_policy;  // null for geometric
};

LoadedPolicy load_policy(const std::string& spec) {
  LoadedPolicy p;
  p.record.policy = spec;
  if (spec == kGeometric) {
    p.record.variant = kGeometric;
    p.record.label = "classical control";
    return p;
  }
  if (spec.rfind("c:", 0) == 0) {  // an exported C actor built as a shared object
    const std::string so = spec.substr(2);
    if (!fs::is_regular_file(so))
      throw std::runtime_error("--policy " + spec + ": no such shared object " + so);
    deploy::CPolicyInfo info;
    try {
      p.agent_policy = deploy::load_c_policy(so, &info);
    } catch (const std::exception& e) {
      throw std::runtime_error("--policy " + spec + ": " + e.what());
    }
    p.record.policy_sha256 = harness::sha256_file(so);
    p.record.variant = info.variant;
    p.record.label = info.variant + " (C export of " + info.source_sha256.substr(0, 12) + ")";
    return p;
  }
  if (!fs::is_regular_file(spec))
    throw std::runtime_error("--policy " + spec + ": no such policy file (expected 'geometric' or "
                             "a file written by gear train)");
  std::unique_ptr<policies::Agent> agent;
  try {
    agent = policies::load_agent(spec);
  } catch (const std::exception& e) {
    throw std::runtime_error("--policy " + spec + ": cannot load agent: " + e.what());
  }
  p.record.policy_sha256 = harness::sha256_file(spec);
  p.record.variant = agent->variant();
  p.record.label = agent->variant();
  p.agent_policy = agent->as_policy();
  return p;
}

harness::Scenario load_scenario_checked(const std::string& path) {
  try {
    return harness::load_scenario(path);
  } catch (const harness::ScenarioError& e) {
    throw std::runtime_error(e.what());
  }
}

reports::ScenarioRecord scenario_record(const harness::Scenario& sc, int episodes) {
  reports::ScenarioRecord r;
  r.path = sc.path;
  r.sha256 = sc.sha256;
  r.name = sc.name;
  r.task = sc.task;
  r.episodes = episodes;
  r.seed = sc.seed;
  r.train = sc.train;
  if (sc.distribution == harness::CommandDistribution::uniform) {
    r.cmd = sc.cmd;
  } else {
    const auto [lo, hi] = std::minmax_element(sc.cmd_values.begin(), sc.cmd_values.end());
    r.cmd = {*lo, *hi};
  }
  return r;
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}


std::string command_line(const EvalArgs& a, const std::string& sub) {
  std::string s = "gear " + sub;
  for (const auto& p : a.policies) s += " --policy " + p;
  for (const auto& l : a.labels) s += " --label '" + l + "'";
  s += " --scenario";
  for (const auto& p : a.scenarios) s += " " + p;
  if (a.episodes >= 0) s += " --episodes " + std::to_string(a.episodes);
  if (a.seed) s += " --seed " + std::to_string(*a.seed);
  if (a.threads > 0) s += " --threads " + std::to_string(a.threads);
  if (a.record != EvalArgs{}.record) s += " --record " + std::to_string(a.record);
  if (!a.plots) s += " --no-plots";
  s += " --out " + a.out;
  return s;
}

void print_row(const std::string& label, const std::string& scenario,
               const metrics::SplitMetrics& m) {
  std::printf("  %-22s %-16s %-4s %6d  %6.2f %% [%6.2f, %6.2f]  SCD %8.4f  %s %8.4f\n",
              label.c_str(), scenario.c_str(), std::string(metrics::to_string(m.split)).c_str(),
              m.episodes, 100 * m.success_rate, 100 * m.success_ci.lo, 100 * m.success_ci.hi,
              m.scd, std::string(metrics::primary_error_name(m.task)).c_str(), m.error_mean);
}

}  // namespace

// every rank runs its block of the scenario's episodes (comm::block); every rank returns
// all of them, in index order, bit for bit what one process computes (an episode depends
// only on (seed, index) and the policy)
harness::RunResult run_on_ranks(const harness::Scenario& sc, const harness::Policy& policy,
                                harness::RunOptions opt, int k) {
  if (k == 1) return harness::run_scenario(sc, policy, opt);
  const auto t0 = std::chrono::steady_clock::now();
  const long long n = opt.episodes < 0 ? sc.episodes : opt.episodes;
  comm::block(n, comm::rank(), k, &opt.first, &opt.count);
  const harness::RunResult mine = harness::run_scenario(sc, policy, opt);
  harness::RunResult all;
  for (const auto& part : comm::allgather(harness::encode_episodes(mine.episodes)))
    harness::decode_episodes(part, all.episodes);
  std::vector<double> steps{static_cast<double>(mine.env_steps)};
  comm::allreduce_sum(steps);
  all.env_steps = static_cast<long long>(steps[0]);
  all.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return all;
}

reports::EvalReport evaluate(const EvalArgs& a, const std::string& sub) {
  if (a.policies.empty()) throw std::runtime_error("--policy: give at least one policy");
  if (a.scenarios.empty()) throw std::runtime_error("--scenario: give at least one scenario file");
  if (a.episodes == 0 || a.episodes < -1)
    throw std::runtime_error("--episodes: must be >= 1, got " + std::to_string(a.episodes));
  if (a.threads < 0) throw std::runtime_error("--threads: must be >= 0 (0 = all cores)");
  if (a.record < 0) throw std::runtime_error("--record: must be >= 0");

  // --- inputs first: scenarios, policies, output directory ---
  const int ranks = a.local ? 1 : comm::size();  // the processes that share the episodes
  std::vector<harness::Scenario> scenarios;
  for (const auto& path : a.scenarios) {
    scenarios.push_back(load_scenario_checked(path));
    // a report's rows are keyed by scenario name: two of one name could not be told apart
    for (std::size_t i = 0; i + 1 < scenarios.size(); ++i)
      if (scenarios[i].name == scenarios.back().name)
        throw std::runtime_error("--scenario " + path + ": name '" + scenarios.back().name + "' is also the name of " +
                                 a.scenarios[i] + " (one report needs scenarios of distinct names)");
    if (a.seed) scenarios.back().seed = *a.seed;
    const int n = a.episodes > 0 ? a.episodes : scenarios.back().episodes;
    if (ranks > n)
      throw std::runtime_error("mpirun -np " + std::to_string(ranks) + ": more ranks than the " +
                               std::to_string(n) + " episodes of " + path);
  }
  std::vector<LoadedPolicy> loaded;
  std::set<std::string> labels;
  if (!a.labels.empty() && a.labels.size() != a.policies.size())
    throw std::logic_error("evaluate: one label per policy");
  for (std::size_t i = 0; i < a.policies.size(); ++i) {
    loaded.push_back(load_policy(a.policies[i]));
    if (!a.labels.empty()) loaded.back().record.label = a.labels[i];
    // distinct row labels (two files of one variant): "variant #2"
    std::string& label = loaded.back().record.label;
    const std::string base = label;
    for (int k = 2; labels.count(label); ++k) label = base + " #" + std::to_string(k);
    labels.insert(label);
  }
  if (!a.out.empty()) {  // "" : the caller writes nothing
    reports::check_out_dir(a.out);
    std::vector<std::string> inputs = a.policies;
    inputs.insert(inputs.end(), a.scenarios.begin(), a.scenarios.end());
    inputs.push_back(a.paper_table);
    reports::check_inputs_outside(a.out, inputs);
  }
  // the paper table is read when the report is written: a bad --paper-table fails now
  if (!a.paper_table.empty()) {
    if (const auto path = reports::find_paper_table(a.paper_table)) reports::load_paper_table(*path);
  }

  reports::EvalReport report;
  report.started_utc = utc_now();
  report.command_line = a.command_line.empty() ? command_line(a, sub) : a.command_line;
  report.seed = a.seed;
  if (a.episodes > 0) report.episodes = a.episodes;
  report.ranks = ranks;
  report.threads = a.threads > 0 ? a.threads
                                 : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  report.build = reports::this_build(git_rev());
  for (const auto& sc : scenarios)
    report.scenarios.push_back(scenario_record(sc, a.episodes > 0 ? a.episodes : sc.episodes));

  harness::RunOptions opt;
  opt.episodes = a.episodes;
  opt.threads = report.threads;
  opt.record_trajectories = a.plots ? a.record : 0;  // trajectories feed the plots only

  std::printf("gear %s: %zu policies x %zu scenarios, %d threads", sub.c_str(), loaded.size(),
              scenarios.size(), report.threads);
  if (ranks > 1) std::printf(" on each of %d MPI ranks", ranks);
  std::printf("\n");
  std::printf("  %-22s %-16s %-4s %6s  %-26s  %-12s  %s\n", "policy", "scenario", "split",
              "eps", "success [95 % Wilson]", "", "primary error (mean)");
  for (auto& lp : loaded) {
    for (std::size_t s = 0; s < scenarios.size(); ++s) {
      const harness::Scenario& sc = scenarios[s];
      std::unique_ptr<harness::Policy> geometric;
      if (!lp.agent_policy)
        geometric = std::make_unique<harness::GeometricController>(physics::preset(sc.preset),
                                                                   sc.task_params);
      const harness::Policy& policy = lp.agent_policy ? *lp.agent_policy : *geometric;
      harness::RunResult rr = run_on_ranks(sc, policy, opt, ranks);
      reports::TaskRun run;
      run.scenario = static_cast<int>(s);
      run.metrics = metrics::compute_task_metrics(sc.task, rr.episodes);
      run.episodes = std::move(rr.episodes);
      run.env_steps = rr.env_steps;
      run.wall_s = rr.wall_s;
      report.env_steps += run.env_steps;
      report.wall_s += run.wall_s;
      for (const auto& m : run.metrics) print_row(lp.record.label, sc.name, m);
      std::printf("  %-22s %-16s %lld env steps in %.2f s = %.0f env-steps/s\n", "", "",
                  run.env_steps, run.wall_s, run.wall_s > 0 ? run.env_steps / run.wall_s : 0.0);
      std::fflush(stdout);
      lp.record.runs.push_back(std::move(run));
    }
    report.policies.push_back(std::move(lp.record));
  }
  std::printf("evaluation: %lld env steps in %.2f s = %.0f env-steps/s (%d threads)\n",
              report.env_steps, report.wall_s,
              report.wall_s > 0 ? report.env_steps / report.wall_s : 0.0, report.threads);
  return report;
}

void write(const reports::EvalReport& report, const EvalArgs& a,
           std::vector<std::pair<std::string, std::string>> extra) {
  if (comm::rank() != 0) return;  // rank 0 writes the report; the others hold the same one
  reports::WriteOptions wo;
  wo.paper_table = a.paper_table;
  wo.plots = a.plots;
  wo.extra_files = std::move(extra);
  const auto files = reports::write_eval_report(report, a.out, wo);
  const auto n_png = std::count_if(files.begin(), files.end(), [](const std::string& f) {
    return f.size() > 4 && f.substr(f.size() - 4) == ".png";
  });
  std::printf("wrote %s: results.json, results.csv, episodes.csv, summary.md, %ld plots\n", a.out.c_str(),
              static_cast<long>(n_png));
}

namespace {

void add_common(CLI::App* cmd, EvalArgs& a) {
  cmd->add_option("--episodes", a.episodes, "episodes per scenario (default: the scenario's)")
      ->check(CLI::Range(1, 10000000));
  // as a double the check also catches values past 2^63 that would wrap
  cmd->add_option("--seed", a.seed, "seed for every scenario in [0, 9.2e18] (default: each scenario's)")
      ->check(CLI::Range(0.0, 9.2e18));
  cmd->add_option("--threads", a.threads, "worker threads (default 0 = all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--out", a.out, "output directory (replaced as a whole on success)")->required()->check(kNonEmpty);
  cmd->add_option("--paper-table", a.paper_table,
                  "the paper's Table I JSON (default: ../shared/paper/table1.json, else "
                  "reports/paper_table1.json)");
  // the plots draw at most 5 trajectories; each costs ~130 KB per 5 s episode
  cmd->add_option("--record", a.record, "episodes per scenario that keep a trajectory (plots)")
      ->check(CLI::Range(0, 100));
  cmd->add_flag_callback("--no-plots", [&a] { a.plots = false; }, "skip the PNG figures");
}

// --- gear check ---

struct CheckArgs {
  std::string baseline;
  bool update = false;
};

// shipped policies under the working directory (the repo root): policies/<name>/policy, a
// campaign's policies/<variant>/seed<S>/policy, and those of a campaign whose policies_dir
// is a folder of policies/ (policies/<dir>/<variant>/seed<S>/policy)
std::vector<std::string> shipped_policies() {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory("policies", ec)) return out;
  const auto seed_runs = [&](const fs::path& variant_dir) {  // the seed<S>/policy files below it
    bool any = false;
    for (const auto& s : fs::directory_iterator(variant_dir, ec)) {
      const std::string name = s.path().filename().string();
      const bool seed_dir = name.size() > 4 && name.rfind("seed", 0) == 0 &&
                            name.find_first_not_of("0123456789", 4) == std::string::npos;
      if (s.is_directory() && seed_dir && fs::is_regular_file(s.path() / "policy")) {
        out.push_back((s.path() / "policy").generic_string());
        any = true;
      }
    }
    return any;
  };
  for (const auto& d : fs::directory_iterator("policies", ec)) {
    if (!d.is_directory()) continue;
    if (fs::is_regular_file(d.path() / "policy")) out.push_back((d.path() / "policy").generic_string());
    if (seed_runs(d.path())) continue;
    for (const auto& v : fs::directory_iterator(d.path(), ec))
      if (v.is_directory()) seed_runs(v.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

void run_check(EvalArgs a, const CheckArgs& c) {
  const metrics::Baseline base = metrics::load_baseline(c.baseline);
  reports::check_inputs_outside(a.out, {c.baseline});  // --update rewrites it in place
  // what to evaluate: the baseline's policies that exist, geometric, every shipped one
  std::vector<std::string> missing;
  std::vector<std::string> specs{kGeometric};
  auto add = [&](const std::string& p) {
    if (std::find(specs.begin(), specs.end(), p) == specs.end()) specs.push_back(p);
  };
  for (std::size_t i = 0; i < base.policies.size(); ++i) {
    const std::string& p = base.policies[i];
    if (p != kGeometric && !fs::is_regular_file(p)) {
      missing.push_back(p);
      continue;
    }
    try {  // a damaged or foreign file the baseline lists is the baseline's entry, named so
      if (p != kGeometric && p.rfind("c:", 0) != 0) policies::load_agent(p);
    } catch (const std::exception& e) {
      throw std::runtime_error(c.baseline + ": policies[" + std::to_string(i) + "]: " + e.what());
    }
    add(p);
  }
  for (const auto& p : shipped_policies()) add(p);
  a.policies = specs;
  a.scenarios = base.scenarios;
  // the baseline names its scenarios: a bad one is the baseline's fault, said so
  for (std::size_t i = 0; i < base.scenarios.size(); ++i) {
    try {
      load_scenario_checked(base.scenarios[i]);
    } catch (const std::exception& e) {
      throw std::runtime_error(c.baseline + ": scenarios[" + std::to_string(i) + "]: " + e.what());
    }
  }

  const reports::EvalReport report = evaluate(a, "check");
  std::vector<metrics::PolicyMetrics> current;
  for (const auto& p : report.policies) {
    std::vector<metrics::SplitMetrics> rows;
    for (const auto& run : p.runs) rows.insert(rows.end(), run.metrics.begin(), run.metrics.end());
    current.emplace_back(p.policy, std::move(rows));
  }

  auto verdicts = metrics::check_regression(base, current);
  // a policy file that is not the one the baseline was made from fails as such
  int replaced = 0;  // entries that fail for that alone
  for (const auto& p : report.policies) {
    const auto it = base.sha256.find(p.policy);
    if (it == base.sha256.end() || it->second == p.policy_sha256) continue;
    for (auto& v : verdicts) {
      if (v.base.policy != p.policy || !v.pass) continue;
      v.pass = false;
      ++replaced;
      v.message = p.policy + ": a different policy file than the baseline's (sha256 " + p.policy_sha256.substr(0, 12) +
                  "…, baseline " + it->second.substr(0, 12) + "…): " + v.message;
    }
  }
  nlohmann::json j;
  j["baseline"] = c.baseline;
  j["entries"] = nlohmann::json::array();
  int failed = 0;
  std::printf("regression check against %s (%zu entries):\n", c.baseline.c_str(), verdicts.size());
  for (const auto& v : verdicts) {
    std::printf("  %s\n", v.message.c_str());
    failed += v.pass ? 0 : 1;
    j["entries"].push_back({{"policy", v.base.policy},
                            {"task", std::string(harness::to_string(v.base.task))},
                            {"split", std::string(metrics::to_string(v.base.split))},
                            {"baseline_successes", v.base.successes},
                            {"baseline_episodes", v.base.episodes},
                            {"floor", v.base_ci.lo},
                            {"success_rate", v.found ? nlohmann::json(v.current.success_rate)
                                                     : nlohmann::json(nullptr)},
                            {"pass", v.pass},
                            {"message", v.message}});
  }
  for (const auto& p : missing) std::printf("  %s: policy file missing (its entries fail)\n", p.c_str());
  for (const auto& [policy, rows] : current)
    if (std::find(base.policies.begin(), base.policies.end(), policy) == base.policies.end())
      std::printf("  %s: no baseline yet (evaluated, not checked; gear check --update adds it)\n",
                  policy.c_str());
  j["failed"] = failed;
  j["pass"] = failed == 0;
  write(report, a, {{"check.json", j.dump(2) + "\n"}});

  if (c.update) {
    metrics::Baseline updated = metrics::make_baseline(base.scenarios, current);
    for (const auto& p : report.policies)
      if (!p.policy_sha256.empty()) updated.sha256[p.policy] = p.policy_sha256;
    if (comm::rank() == 0) metrics::save_baseline(updated, c.baseline);
    std::printf("updated %s from this run\n", c.baseline.c_str());
    return;
  }
  if (failed > 0) {
    // a deleted or renamed policy fails as such, not as a success rate below its floor
    // and one that is another file than the baseline's as such
    int gone = 0;
    for (const auto& v : verdicts)
      gone += !v.pass && std::find(missing.begin(), missing.end(), v.base.policy) != missing.end();
    std::string why;
    if (failed > gone + replaced)
      why = std::to_string(failed - gone - replaced) + " of " + std::to_string(verdicts.size()) +
            " baseline entries below their Wilson floor";
    if (replaced > 0)
      why += std::string(why.empty() ? "" : "; ") + std::to_string(replaced) +
             " entries of a policy file other than the baseline's (sha256)";
    if (!missing.empty()) {
      why += std::string(why.empty() ? "" : "; ") + std::to_string(gone) + " entries of " +
             std::to_string(missing.size()) + " missing policy file(s):";
      for (const auto& p : missing) why += " " + p;
    }
    throw std::runtime_error("regression check failed: " + why + " (see " + a.out + "/check.json)");
  }
  std::printf("regression check passed (%zu entries)\n", verdicts.size());
}

}  // namespace

void add_eval(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand(
      "eval", "evaluate policies on scenarios; writes results.json/.csv, episodes.csv, summary.md, plots");
  cmd->add_option("--policy", args->policies,
                  "'geometric', a saved agent file, or c:FILE.so (an actor from gear export "
                  "--format c, compiled as a shared object); repeat for one row per policy")
      ->required();
  cmd->add_option("--scenario", args->scenarios, "scenario JSON files")->required();
  cmd->add_option("--label", args->labels, "row label per --policy, in order (default: the variant's name)")
      ->check(kLabel);
  add_common(cmd, *args);
  cmd->callback([args] {
    if (!args->labels.empty() && args->labels.size() != args->policies.size())
      throw std::runtime_error("--label: give one per --policy (" + std::to_string(args->policies.size()) +
                               " policies, " + std::to_string(args->labels.size()) + " labels)");
    write(evaluate(*args, "eval"), *args);
  });

  // the CI regression check shares the evaluation above
  auto cargs = std::make_shared<EvalArgs>();
  auto check = std::make_shared<CheckArgs>();
  auto* chk = app.add_subcommand(
      "check", "CI regression: evaluate shipped policies on the baseline's fixed-seed scenarios "
               "and fail below the baseline's Wilson margin");
  chk->add_option("--baseline", check->baseline, "baseline JSON (e.g. reports/ci_baseline.json)")
      ->required();
  chk->add_flag("--update", check->update, "rewrite the baseline from this run instead of failing");
  add_common(chk, *cargs);
  chk->callback([cargs, check] { run_check(*cargs, *check); });
}

}  // namespace gear::cli
