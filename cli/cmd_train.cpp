// gear train: PPO training of one variant (policies/trainer.h) into a run directory:
// DIR/config.json (everything to reproduce it), DIR/train_log.csv, DIR/checkpoint/
// (latest segment start), DIR/policy (final agent, for gear eval --policy) and
// DIR/curves/*.png. --resume continues from DIR/checkpoint with DIR/config.json; --init
// starts from a trained policy instead of fresh weights (fine-tuning, recorded in config.json).
// Also gear curves: the training-curve PNGs of one or more train_log.csv files.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "harness/sha256.h"
#include "policies/agent.h"
#include "policies/train_config.h"
#include "policies/trainer.h"
#include "reports/training_curves.h"

namespace gear::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using policies::TrainConfig;
using policies::Trainer;
using policies::TrainLogRow;

struct TrainArgs {
  std::string variant, tasks, config = "policies/configs/gear.json", out;
  std::string init;  // warm start: a policy file of the same variant and architecture
  long long steps = 0;
  long long seed = -1;
  int threads = 0;
  bool resume = false;
};

std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const long long t = static_cast<long long>(s + 0.5);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%lldh%02lldm", t / 3600, (t / 60) % 60);
  else std::snprintf(buf, sizeof buf, "%lldm%02llds", t / 60, t % 60);
  return buf;
}

std::string fmt_count(double x) {
  char buf[32];
  if (x >= 1e9) std::snprintf(buf, sizeof buf, "%.2fG", x / 1e9);
  else if (x >= 1e6) std::snprintf(buf, sizeof buf, "%.2fM", x / 1e6);
  else if (x >= 1e3) std::snprintf(buf, sizeof buf, "%.1fk", x / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f", x);
  return buf;
}

// per-task "hover 12.3/45%" for the tasks being trained
std::string task_summary(const TrainLogRow& r, const TrainConfig& c) {
  std::string s;
  for (harness::Task t : harness::kAllTasks) {
    const int k = static_cast<int>(t);
    if (c.tasks.weight[k] <= 0) continue;
    char buf[64];
    if (r.episodes[k] > 0) {
      std::snprintf(buf, sizeof buf, " %s %.1f/%.0f%%", std::string(harness::to_string(t)).c_str(), r.ret[k],
                    100.0 * r.success[k]);
    } else {
      std::snprintf(buf, sizeof buf, " %s -", std::string(harness::to_string(t)).c_str());
    }
    s += buf;
  }
  return s;
}

class Progress {
 public:
  Progress(const Trainer& t) : trainer_(t), tty_(isatty(STDERR_FILENO) == 1) {}
  void row(const TrainLogRow& r, double session_s, std::int64_t session_steps) {
    const TrainConfig& c = trainer_.config();
    const double frac = std::min(1.0, double(r.steps) / double(c.total_steps));
    const double rate = session_steps > 0 ? double(session_steps) / session_s : 0.0;
    const double eta = rate > 0 ? double(c.total_steps - r.steps) / rate : NAN;
    char head[160];
    std::snprintf(head, sizeof head, "%3.0f%% %s/%s steps  %s sps  %s elapsed  ETA %s  lr %.2g  kl %.4f", 100 * frac,
                  fmt_count(double(r.steps)).c_str(), fmt_count(double(c.total_steps)).c_str(),
                  fmt_count(r.sps).c_str(), fmt_duration(r.wall_s).c_str(), fmt_duration(eta).c_str(), r.lr, r.kl);
    const std::string tasks = task_summary(r, c);
    if (tty_) {
      const int width = 24, fill = static_cast<int>(frac * width + 0.5);
      std::string bar = "[" + std::string(fill, '#') + std::string(width - fill, '-') + "] ";
      std::cerr << "\r\033[2K" << bar << head << " |" << tasks << std::flush;
    } else {
      std::cerr << "train: it " << r.iteration << " " << head << " |" << tasks << "\n";
    }
  }
  void finish() {
    if (tty_) std::cerr << "\n";
  }

 private:
  const Trainer& trainer_;
  bool tty_;
};

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json run_record(const TrainArgs& a, const TrainConfig& c, const std::string& config_file) {
  json j;
  j["variant"] = a.variant;
  j["seed"] = c.seed;
  j["threads"] = c.threads;
  j["git_rev"] = git_rev();
  j["config_file"] = config_file;
  json tasks = json::array();
  for (harness::Task t : harness::kAllTasks)
    if (c.tasks.weight[static_cast<int>(t)] > 0) tasks.push_back(std::string(harness::to_string(t)));
  j["tasks"] = tasks;
  j["train_config"] = json::parse(policies::train_config_to_json_text(c));
  j["resumed"] = json::array();
  if (!a.init.empty()) j["init"] = {{"policy", a.init}, {"sha256", harness::sha256_file(a.init)}};
  return j;
}

void run_train(const TrainArgs& a) {
  const fs::path out(a.out);
  const fs::path config_path = out / "config.json", log_path = out / "train_log.csv",
                 ckpt = out / "checkpoint", policy_path = out / "policy";
  TrainConfig cfg;
  json record;
  std::unique_ptr<Trainer> trainer;
  std::string variant = a.variant;

  if (a.resume) {
    // the run directory's own config decides; only --steps (longer run) and --threads
    // (which must match) may be given
    if (!fs::exists(ckpt / "trainer.json")) {
      throw std::runtime_error(ckpt.string() + ": no checkpoint to resume from");
    }
    record = json::parse(read_text(config_path));
    const std::string saved_variant = record.at("variant").get<std::string>();
    if (!variant.empty() && variant != saved_variant) {
      throw std::runtime_error("--variant " + variant + " differs from the run's " + saved_variant + " (" +
                               config_path.string() + ")");
    }
    if (!a.tasks.empty() || a.seed >= 0) {
      throw std::runtime_error("--tasks and --seed cannot change on --resume (" + config_path.string() + " decides)");
    }
    variant = saved_variant;
    cfg = policies::train_config_from_json_text(record.at("train_config").dump(), config_path.string());
    if (a.threads > 0 && a.threads != cfg.threads) {
      throw std::runtime_error("--threads " + std::to_string(a.threads) + " differs from the run's " +
                               std::to_string(cfg.threads) + ": rows would not match the uninterrupted run");
    }
    if (a.steps > 0) cfg.total_steps = a.steps;
    trainer = Trainer::resume(cfg, ckpt.string());
    // the log is rewritten from the checkpoint: rows after it are redone identically
    std::string csv = policies::train_log_header() + "\n";
    for (const TrainLogRow& r : trainer->log()) csv += policies::format_train_log_row(r) + "\n";
    write_text(log_path, csv);
    record["train_config"]["total_steps"] = cfg.total_steps;
    record["resumed"].push_back({{"iteration", trainer->iteration()}, {"git_rev", git_rev()}});
    write_text(config_path, record.dump(2) + "\n");
    std::cerr << "train: resumed " << out.string() << " at iteration " << trainer->iteration() << "\n";
  } else {
    if (variant.empty()) throw std::runtime_error("--variant is required");
    if (fs::exists(log_path) || fs::exists(ckpt)) {
      throw std::runtime_error(out.string() + " already holds a training run; use --resume or another --out");
    }
    cfg = policies::load_train_config(a.config);
    if (a.seed >= 0) cfg.seed = static_cast<std::uint64_t>(a.seed);
    if (a.threads > 0) cfg.threads = a.threads;
    if (a.steps > 0) cfg.total_steps = a.steps;
    if (!a.tasks.empty()) policies::restrict_tasks(cfg, policies::parse_task_list(a.tasks));
    policies::validate(cfg);
    // build everything before writing anything: a bad variant leaves no directory behind
    std::unique_ptr<policies::Agent> agent;
    if (a.init.empty()) {
      agent = policies::make_agent(variant, cfg.agent, cfg.seed);
    } else {
      // fine-tuning: weights, normaliser and Adam state from the policy; the trainer's
      // value statistics, counters and curriculum start afresh from the config
      agent = policies::load_agent(a.init, variant);
      const policies::AgentConfig& have = agent->config();
      if (have.hidden != cfg.agent.hidden || have.layers != cfg.agent.layers ||
          have.film_hidden != cfg.agent.film_hidden) {
        throw std::runtime_error(a.init + ": field 'config' (hidden " + std::to_string(have.hidden) + ", layers " +
                                 std::to_string(have.layers) + ", film_hidden " + std::to_string(have.film_hidden) +
                                 ") differs from the training config's agent (" + a.config + ")");
      }
      agent->set_mirror(cfg.agent.mirror);  // behaviour, not shape: the config decides
    }
    trainer = std::make_unique<Trainer>(cfg, std::move(agent));
    fs::create_directories(out);
    TrainArgs rec_args = a;
    rec_args.variant = variant;
    record = run_record(rec_args, cfg, a.config);
    write_text(config_path, record.dump(2) + "\n");
    write_text(log_path, policies::train_log_header() + "\n");
  }

  std::ofstream log(log_path, std::ios::app | std::ios::binary);
  if (!log) throw std::runtime_error("cannot append to " + log_path.string());
  Progress progress(*trainer);
  const auto session_start = std::chrono::steady_clock::now();
  const std::int64_t session_steps0 = trainer->steps();
  while (!trainer->done()) {
    if (trainer->iteration() > 0 && trainer->at_segment_start()) trainer->save_checkpoint(ckpt.string());
    if (trainer->iterate()) {
      const TrainLogRow& r = trainer->last_row();
      log << policies::format_train_log_row(r) << "\n";
      log.flush();
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count();
      progress.row(r, s, trainer->steps() - session_steps0);
    }
  }
  progress.finish();
  log.close();
  trainer->agent().save(policy_path.string());
  // a check that the policy file loads as what gear eval will see
  policies::load_agent(policy_path.string(), variant);
  const auto pngs = reports::write_training_curves({log_path.string()}, (out / "curves").string(),
                                                   variant + " seed " + std::to_string(cfg.seed));
  const TrainLogRow& last = trainer->last_row();
  std::cout << "train: " << variant << " " << trainer->steps() << " steps in " << fmt_duration(last.wall_s)
            << ", last sps " << fmt_count(last.sps) << ", policy " << policy_path.string() << ", "
            << pngs.size() << " curve PNGs in " << (out / "curves").string() << "\n";
}

}  // namespace

void add_train(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand("train", "PPO training of one variant (SPEC §7) into --out DIR");
  cmd->add_option("--variant", args->variant, "variant name (gear variants)");
  cmd->add_option("--tasks", args->tasks, "comma-separated subset of hover,flip,roll,rotate (default: all)");
  cmd->add_option("--steps", args->steps, "total env steps (overrides total_steps)")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", args->seed, "run seed (overrides seed)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--config", args->config, "training config JSON")->capture_default_str();
  cmd->add_option("--threads", args->threads, "worker threads (overrides threads)")->check(CLI::PositiveNumber);
  cmd->add_option("--out", args->out, "run directory")->required();
  cmd->add_flag("--resume", args->resume, "continue the run in --out from its last checkpoint");
  cmd->add_option("--init", args->init, "start from this policy (same variant and sizes): fine-tuning")
      ->check(CLI::ExistingFile)
      ->excludes("--resume");
  cmd->callback([args] { run_train(*args); });

  auto cargs = std::make_shared<std::pair<std::vector<std::string>, std::string>>();
  auto* curves = app.add_subcommand("curves", "training-curve PNGs from train_log.csv files (seeds -> 95% CI)");
  curves->add_option("--log", cargs->first, "train_log.csv (repeat for seeds)")->required()->check(CLI::ExistingFile);
  curves->add_option("--out", cargs->second, "output directory")->required();
  curves->callback([cargs] {
    const auto pngs = reports::write_training_curves(cargs->first, cargs->second, "");
    for (const auto& p : pngs) std::cout << p << "\n";
  });
}

}  // namespace gear::cli
