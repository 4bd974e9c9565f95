// Running a training recipe into a run directory (cli/train_run.h): one stage as a plain
// run, or the stages of a recipe one after the other, each resumable, then the recipe's
// selection of the run's policy among its snapshots, if it has one.
#include "cli/train_run.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/eval_run.h"
#include "cli/text_file.h"
#include "comm/comm.h"
#include "harness/json_limits.h"
#include "harness/scenario.h"
#include "harness/sha256.h"
#include "policies/agent.h"
#include "policies/train_config.h"
#include "policies/train_recipe.h"
#include "policies/trainer.h"
#include "policies/variants.h"
#include "reports/results_json.h"
#include "reports/staged_dir.h"
#include "reports/training_curves.h"

namespace gear::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using policies::TrainConfig;
using policies::Trainer;
using policies::TrainLogRow;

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
  Progress(const Trainer& t, std::string label)
      : trainer_(t), label_(std::move(label)), tty_(isatty(STDERR_FILENO) == 1) {}
  void row(const TrainLogRow& r, double session_s, std::int64_t session_steps) {
    if (quiet_) return;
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
      std::cerr << "\r\033[2K" << label_ << bar << head << " |" << tasks << std::flush;
    } else {
      std::cerr << "train: " << label_ << "it " << r.iteration << " " << head << " |" << tasks << "\n";
    }
  }
  void finish() {
    if (tty_ && !quiet_) std::cerr << "\n";
  }

 private:
  const Trainer& trainer_;
  // a data-parallel run reports from rank 0 only (the other ranks hold the same numbers)
  const bool quiet_ = comm::split_training() && comm::rank() != 0;
  std::string label_;
  bool tty_;
};

// where a stage sits in the whole run: added to its log's iteration, steps and wall_s
struct Offset {
  std::int64_t iteration = 0, steps = 0;
  double wall_s = 0;
};

// called after every log row with the row already offset to the whole run
using RowHook = std::function<void(const Trainer&, const TrainLogRow&)>;

json run_record(const std::string& variant, const TrainConfig& c, const std::string& config_file,
                const std::string& init) {
  json j;
  j["variant"] = variant;
  j["seed"] = c.seed;
  j["threads"] = c.threads;
  j["git_rev"] = git_rev();
  j["build"] = build_record();
  j["config_file"] = config_file;
  if (fs::is_regular_file(config_file)) j["config_sha256"] = harness::sha256_file(config_file);
  json tasks = json::array();
  for (harness::Task t : harness::kAllTasks)
    if (c.tasks.weight[static_cast<int>(t)] > 0) tasks.push_back(std::string(harness::to_string(t)));
  j["tasks"] = tasks;
  j["train_config"] = json::parse(policies::train_config_to_json_text(c));
  j["resumed"] = json::array();
  if (!init.empty()) j["init"] = {{"policy", init}, {"sha256", harness::sha256_file(init)}};
  return j;
}

// the agent a fresh run starts from: new weights, or a policy's (fine-tuning)
std::unique_ptr<policies::Agent> initial_agent(const std::string& variant, const TrainConfig& cfg,
                                               const std::string& init, const std::string& config_file) {
  if (init.empty()) return policies::make_agent(variant, cfg.agent, cfg.seed);
  // weights, normaliser and Adam state from the policy; the trainer's value statistics,
  // counters and curriculum start afresh from the config
  auto agent = policies::load_agent(init, variant);
  const policies::AgentConfig& have = agent->config();
  if (have.hidden != cfg.agent.hidden || have.layers != cfg.agent.layers ||
      have.film_hidden != cfg.agent.film_hidden) {
    throw std::runtime_error(init + ": field 'config' (hidden " + std::to_string(have.hidden) + ", layers " +
                             std::to_string(have.layers) + ", film_hidden " + std::to_string(have.film_hidden) +
                             ") differs from the training config's agent (" + config_file + ")");
  }
  agent->set_mirror(cfg.agent.mirror);  // behaviour, not shape: the config decides
  return agent;
}

// a fresh run in dir; the agent is built before anything is written
std::unique_ptr<Trainer> start_run(const std::string& variant, const TrainConfig& cfg, const std::string& init,
                                   const std::string& config_file, const fs::path& dir, json extra = {}) {
  auto trainer = std::make_unique<Trainer>(cfg, initial_agent(variant, cfg, init, config_file));
  fs::create_directories(dir);
  json record = run_record(variant, cfg, config_file, init);
  if (extra.is_object()) record.update(extra);
  write_text(dir / "config.json", record.dump(2) + "\n");
  write_text(dir / "train_log.csv", policies::train_log_header() + "\n");
  return trainer;
}

// continue the run in dir from its checkpoint; rewrites its log up to the checkpoint
std::unique_ptr<Trainer> resume_run(const fs::path& dir, long long steps, int threads, std::string& variant) {
  const fs::path config_path = dir / "config.json", ckpt = dir / "checkpoint";
  json record = read_run_record(config_path);
  const std::string saved_variant = record.at("variant").get<std::string>();
  if (!variant.empty() && variant != saved_variant) {
    throw std::runtime_error("--variant " + variant + " differs from the run's " + saved_variant + " (" +
                             config_path.string() + ")");
  }
  variant = saved_variant;
  TrainConfig cfg = policies::train_config_from_json_text(record.at("train_config").dump(), config_path.string());
  if (threads > 0 && threads != cfg.threads) {
    throw std::runtime_error("--threads " + std::to_string(threads) + " differs from the run's " +
                             std::to_string(cfg.threads) + ": rows would not match the uninterrupted run");
  }
  if (steps > 0 && steps < cfg.total_steps) {
    // a shorter budget would replace the run's later policy by an older checkpoint
    throw std::runtime_error("--steps " + std::to_string(steps) + " is below the run's total_steps " +
                             std::to_string(cfg.total_steps) + " (" + config_path.string() +
                             "): --resume only continues or extends a run");
  }
  if (steps > 0) cfg.total_steps = steps;
  Trainer::recover_checkpoint(ckpt.string());
  if (fs::exists(ckpt) && !fs::exists(ckpt / "trainer.json")) {
    // checkpoints are moved in whole (tmp + rename): one without its counters was damaged
    // afterwards, and starting again would throw the run's work away
    throw std::runtime_error((ckpt / "trainer.json").string() +
                             ": missing from the checkpoint (incomplete); restore it, or remove " + ckpt.string() +
                             " to train the run again from its start");
  }
  if (!fs::exists(ckpt / "trainer.json")) {
    // stopped before its first checkpoint: nothing to continue, so the run starts again
    // from its recorded config (the same seed and budget give the same run)
    if (record.contains("init"))
      throw std::runtime_error(ckpt.string() + ": no checkpoint, and the run started from " +
                               record["init"].value("policy", std::string("a policy")) +
                               ": start it again without --resume");
    std::cerr << "train: " << dir.string() << " has no checkpoint yet: starting the run again from "
              << config_path.string() << "\n";
    json extra = {{"restarted", true}};
    for (const char* k : {"snapshots", "snapshot_total_steps"})
      if (record.contains(k)) extra[k] = record[k];
    return start_run(variant, cfg, "", record.value("config_file", std::string()), dir, extra);
  }
  auto trainer = Trainer::resume(cfg, ckpt.string());
  // the log is rewritten from the checkpoint: rows after it are redone identically
  std::string csv = policies::train_log_header() + "\n";
  for (const TrainLogRow& r : trainer->log()) csv += policies::format_train_log_row(r) + "\n";
  write_text(dir / "train_log.csv", csv);
  record["train_config"]["total_steps"] = cfg.total_steps;
  record["resumed"].push_back({{"iteration", trainer->iteration()}, {"git_rev", git_rev()}, {"build", build_record()}});
  write_text(config_path, record.dump(2) + "\n");
  std::cerr << "train: resumed " << dir.string() << " at iteration " << trainer->iteration() << "\n";
  return trainer;
}

// SIGINT / SIGTERM during training: the handler only records the signal (the one global a
// handler may touch); the loop ends after the iteration in progress, saves the policy as
// it is and stops with a message naming the checkpoint --resume continues from
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  int signal() const { return g_stop_signal; }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

// iterate to the end, checkpointing at segment starts; then the policy and its curves.
// dir is where this trainer writes (a staged run's stage folder); run is the folder that
// gear train --resume --out takes (the whole run); stage names the stage ("stage 1/2 base"),
// empty for a plain run
void train_to_end(Trainer& trainer, const fs::path& dir, const fs::path& run, const std::string& variant,
                  const std::string& stage, const Offset& off, const RowHook& hook) {
  const fs::path log_path = dir / "train_log.csv", ckpt = dir / "checkpoint";
  std::ofstream log(log_path, std::ios::app | std::ios::binary);
  if (!log) throw std::runtime_error("cannot append to " + log_path.string());
  Progress progress(trainer, stage.empty() ? "" : stage + ": ");
  const auto session_start = std::chrono::steady_clock::now();
  const std::int64_t session_steps0 = trainer.steps();
  const StopSignals stop;
  while (!trainer.done()) {
    if (stop.signal()) {
      progress.finish();
      const fs::path saved = dir / "interrupted.policy";
      trainer.agent().save(saved.string());
      const std::int64_t every = trainer.config().checkpoint_every;
      const std::int64_t at = trainer.iteration() / every * every;
      throw std::runtime_error(std::string(stop.signal() == SIGINT ? "SIGINT" : "SIGTERM") +
                               ": training stopped at iteration " + std::to_string(trainer.iteration()) +
                               "; its policy is in " + saved.string() + "; gear train --resume --out " +
                               run.string() + " continues from " +
                               (at > 0 ? "the checkpoint at iteration " + std::to_string(at)
                                       : "the start (no checkpoint yet)") +
                               (stage.empty() ? "" : " of " + stage));
    }
    if (trainer.iteration() > 0 && trainer.at_segment_start()) trainer.save_checkpoint(ckpt.string());
    if (trainer.iterate()) {
      const TrainLogRow& r = trainer.last_row();
      log << policies::format_train_log_row(r) << "\n";
      log.flush();
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count();
      progress.row(r, s, trainer.steps() - session_steps0);
      if (hook) {
        TrainLogRow whole = r;
        whole.iteration += off.iteration;
        whole.steps += off.steps;
        whole.wall_s += off.wall_s;
        hook(trainer, whole);
      }
    }
  }
  progress.finish();
  log.close();
  const fs::path policy_path = dir / "policy";
  trainer.agent().save(policy_path.string());
  std::error_code gone;
  fs::remove(dir / "interrupted.policy", gone);  // an earlier stop's policy: the run has gone past it
  // a check that the policy file loads as what gear eval will see
  policies::load_agent(policy_path.string(), variant);
  reports::write_training_curves({log_path.string()}, (dir / "curves").string(),
                                 variant + " seed " + std::to_string(trainer.config().seed));
}

// a stage's log rows, offset into the whole run; also returns where the stage ended
std::string offset_log(const fs::path& stage_log, const Offset& off, Offset& end) {
  std::istringstream in(read_text(stage_log));
  std::string line, out;
  std::getline(in, line);
  if (line != policies::train_log_header()) throw std::runtime_error(stage_log.string() + ": unexpected header");
  end = off;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> c = split_csv_line(line);
    // iteration, steps, wall_s are the first three columns (policies/trainer_log.cpp)
    const std::int64_t it = std::stoll(c.at(0)) + off.iteration, st = std::stoll(c.at(1)) + off.steps;
    const double wall = std::stod(c.at(2)) + off.wall_s;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", wall);
    c[0] = std::to_string(it), c[1] = std::to_string(st), c[2] = buf;
    std::string row;
    for (const std::string& x : c) row += (row.empty() ? "" : ",") + x;
    out += row + "\n";
    end = {it, st, wall};
  }
  return out;
}

// policy snapshots at k/K of the whole run (TrainArgs::snapshots)
class Snapshots {
 public:
  Snapshots(fs::path run, int count, std::int64_t total) : run_(std::move(run)), count_(count), total_(total) {}
  void start(std::int64_t steps) { last_ = steps; }
  void row(const Trainer& t, const TrainLogRow& whole, const std::string& stage) {
    for (int k = 1; k <= count_; ++k) {
      const std::int64_t at = (total_ * k + count_ - 1) / count_;
      if (last_ < at && whole.steps >= at) {
        fs::create_directories(snapshot_file(run_, k, ".json").parent_path());
        t.agent().save(snapshot_file(run_, k, ".policy").string());
        const json info = {{"k", k}, {"of", count_}, {"steps", whole.steps}, {"wall_s", whole.wall_s}, {"stage", stage}};
        write_text(snapshot_file(run_, k, ".json"), info.dump(2) + "\n");
      }
    }
    last_ = whole.steps;
  }
  bool on() const { return count_ > 0; }

 private:
  fs::path run_;
  int count_;
  std::int64_t total_, last_ = 0;
};

// K snapshots at k/K of a run of these stages must land on K different log rows (a
// snapshot is taken at a row): more would write the same policy under several names
void check_snapshot_count(int count, const std::vector<const TrainConfig*>& stages, const std::string& option) {
  if (count <= 0) return;
  std::vector<std::int64_t> rows;  // whole-run steps of every row the run writes
  std::int64_t offset = 0, total = 0;
  for (const TrainConfig* c : stages) {
    const std::int64_t per = c->steps_per_iteration(), n = (c->total_steps + per - 1) / per;
    for (std::int64_t it = 1; it <= n; ++it)
      if (it % c->log_every == 0 || it == n) rows.push_back(offset + it * per);
    offset += n * per;
    total += c->total_steps;
  }
  std::size_t r = 0, last_row = rows.size();
  for (int k = 1; k <= count; ++k) {
    const std::int64_t at = (total * k + count - 1) / count;
    while (r < rows.size() && rows[r] < at) ++r;
    if (r == last_row) {
      throw std::runtime_error(option + " " + std::to_string(count) + ": the snapshots at k/" + std::to_string(count) +
                               " of the run do not fall on " + std::to_string(count) + " different log rows (the run writes " +
                               std::to_string(rows.size()) + ", one per log_every iterations)");
    }
    last_row = r;
  }
}

constexpr const char* kLockName = ".gear-train.lock";

// a new run goes into a new or empty folder (a report or anyone's files beside a run would
// be mixed with it, and a later gear eval --out there would remove the run)
void check_out_dir_free(const fs::path& out) {
  const std::string shown = reports::shown_path(out.string());
  if (fs::exists(out / "train_log.csv") || fs::exists(out / "checkpoint") || fs::exists(out / "config.json")) {
    throw std::runtime_error(shown + " already holds a training run; use --resume or another --out");
  }
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) throw std::runtime_error(shown + ": --out exists and is not a directory");
  for (const auto& e : fs::directory_iterator(out, ec))
    if (e.path().filename() != kLockName)
      throw std::runtime_error(shown + ": --out is a non-empty folder that holds no training run (it has " +
                               reports::shown_path(e.path().filename().string()) +
                               "); give a new or empty folder");
}

// One gear train per run folder: an advisory lock on DIR/.gear-train.lock, held for the
// whole call (two --resume of one run would both append to its log). Released with the
// object: the lock file is removed, and so is DIR if this call created it and left it empty
// (a refused start writes nothing).
class RunLock {
 public:
  explicit RunLock(const fs::path& dir) : dir_(dir), file_(dir / kLockName) {
    std::error_code ec;
    created_ = !fs::exists(dir_, ec);
    fs::create_directories(dir_, ec);
    if (ec) throw std::runtime_error(reports::shown_path(dir_.string()) + ": --out: cannot create it (" + ec.message() + ")");
    for (;;) {
      fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd_ < 0) throw std::runtime_error(file_.string() + ": cannot open the run's lock file (" + std::strerror(errno) + ")");
      if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        ::close(fd_);
        fd_ = -1;
        if (err == EWOULDBLOCK)
          throw std::runtime_error(reports::shown_path(dir_.string()) +
                                   ": another gear train is writing this run (it holds " + kLockName +
                                   "); wait for it to end or give another --out");
        throw std::runtime_error(file_.string() + ": cannot lock it (" + std::strerror(err) + ")");
      }
      // a holder that has just released removes the file: only the file at the path counts
      struct stat held {}, at {};
      if (::fstat(fd_, &held) == 0 && ::stat(file_.c_str(), &at) == 0 && held.st_ino == at.st_ino &&
          held.st_dev == at.st_dev)
        break;
      ::close(fd_);
      fd_ = -1;
    }
  }
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  ~RunLock() {
    ::unlink(file_.c_str());
    ::close(fd_);
    std::error_code ec;
    if (created_ && fs::is_empty(dir_, ec)) fs::remove(dir_, ec);
  }

 private:
  fs::path dir_, file_;
  int fd_ = -1;
  bool created_ = false;
};

// --config on --resume must name the run's own file, unchanged (the run goes on with the
// settings config.json recorded); that file edited since the start is only reported
void check_resume_config(const json& record, const TrainArgs& a, const fs::path& config_path) {
  const std::string file = record.value("config_file", std::string());
  const std::string sha = record.value("config_sha256", std::string());
  std::error_code ec;
  if (a.config_given) {
    if (file.empty() || fs::weakly_canonical(a.config, ec) != fs::weakly_canonical(file, ec))
      throw std::runtime_error("--config " + a.config + ": a resumed run keeps its settings, and " +
                               config_path.string() + " names " + (file.empty() ? "no config file" : file) +
                               " (drop --config, or give another --out for a new run)");
    if (!sha.empty() && (!fs::is_regular_file(a.config, ec) || harness::sha256_file(a.config) != sha))
      throw std::runtime_error("--config " + a.config + ": changed since the run started (" + config_path.string() +
                               " recorded sha256 " + sha.substr(0, 12) +
                               "); a resumed run keeps the settings it recorded (drop --config, or start a new run)");
    return;
  }
  if (!file.empty() && !sha.empty() && fs::is_regular_file(file, ec) && harness::sha256_file(file) != sha)
    std::cerr << "gear: note: " << file << " changed since the run started (" << config_path.string()
              << " recorded sha256 " << sha.substr(0, 12) << "); resuming with the settings the run recorded\n";
}

// ---- one stage ----

void run_single(const TrainArgs& a) {
  const fs::path out(a.out);
  std::string variant = a.variant;
  std::unique_ptr<Trainer> trainer;
  if (a.resume) {
    // (--seed and --snapshots were checked against the run's by as_resumed)
    if (!a.tasks.empty()) {
      throw std::runtime_error("--tasks cannot change on --resume (" + (out / "config.json").string() + " decides)");
    }
    trainer = resume_run(out, a.steps, a.threads, variant);
  } else {
    if (variant.empty()) throw std::runtime_error("--variant is required");
    TrainConfig cfg = policies::load_train_config(a.config);
    if (a.seed >= 0) cfg.seed = static_cast<std::uint64_t>(a.seed);
    if (a.threads > 0) cfg.threads = a.threads;
    if (a.steps > 0) cfg.total_steps = a.steps;
    if (!a.tasks.empty()) policies::restrict_tasks(cfg, policies::parse_task_list(a.tasks));
    policies::validate(cfg);
    check_snapshot_count(a.snapshots, {&cfg}, "--snapshots");
    trainer = start_run(variant, cfg, a.init, a.config, out,
                        a.snapshots > 0 ? json{{"snapshots", a.snapshots}, {"snapshot_total_steps", cfg.total_steps}}
                                        : json::object());
  }
  const json record = read_json(out / "config.json");
  // snapshot points of the run as started (a resume with more --steps does not move them)
  Snapshots snaps(out, record.value("snapshots", 0),
                  record.value("snapshot_total_steps", trainer->config().total_steps));
  // from the last row written (a snapshot due between it and the checkpoint is taken at the
  // next row, as the uninterrupted run took it), as a staged run's stages do
  snaps.start(trainer->log().empty() ? 0 : trainer->log().back().steps);
  RowHook hook;
  if (snaps.on()) hook = [&](const Trainer& t, const TrainLogRow& r) { snaps.row(t, r, "train"); };
  train_to_end(*trainer, out, out, variant, "", Offset{}, hook);
  const TrainLogRow& last = trainer->last_row();
  std::cout << "train: " << variant << " " << trainer->steps() << " steps in " << fmt_duration(last.wall_s)
            << ", last sps " << fmt_count(last.sps) << ", policy " << (out / "policy").string() << ", curves in "
            << (out / "curves").string() << "\n";
}

// ---- a staged recipe ----

// DIR/policy from a finished policy file, by copy and rename (a crash leaves no half file)
void install_policy(const fs::path& from, const fs::path& out) {
  const fs::path tmp = out / "policy.tmp";
  fs::copy_file(from, tmp, fs::copy_options::overwrite_existing);
  fs::rename(tmp, out / "policy");
}

// the recipe's `select` (policies/train_recipe.h): every candidate on the scenarios, the
// best into DIR/policy, what was measured into DIR/selection.json
void select_policy(const fs::path& out, const json& record, const fs::path& final_policy, long long final_steps,
                   double final_wall_s) {
  const json& sel = record.at("select");
  const std::string stage = sel.at("stage").get<std::string>();
  const int count = record.at("snapshots").get<int>();
  struct Candidate {
    int k = 0;
    long long steps = 0;
    double wall_s = 0;
    std::string policy;
  };
  std::vector<Candidate> cands;
  // every snapshot before the last must be there: a missing one would shrink the choice
  for (int k = 1; k < count; ++k) {
    const fs::path info = snapshot_file(out, k, ".json"), policy = snapshot_file(out, k, ".policy");
    for (const fs::path& f : {info, policy})
      if (!fs::is_regular_file(f))
        throw std::runtime_error(f.string() + ": missing (the recipe's select chooses among the run's snapshots)");
    const json j = read_json(info);
    try {
      if (j.at("stage").get<std::string>() != stage) continue;
      cands.push_back({k, j.at("steps").get<long long>(), j.at("wall_s").get<double>(), policy.string()});
    } catch (const json::exception& e) {
      throw std::runtime_error(info.string() + ": " + e.what());
    }
  }
  cands.push_back({count, final_steps, final_wall_s, final_policy.string()});
  EvalArgs e;
  for (std::size_t i = 0; i < sel.at("scenarios").size(); ++i) {
    const json& sc = sel["scenarios"][i];
    const std::string p = sc.at("path").get<std::string>();
    // the scenarios the run was started with, not an edited copy
    if (harness::sha256_file(p) != sc.at("sha256").get<std::string>())
      throw std::runtime_error((out / "config.json").string() + ": select.scenarios[" + std::to_string(i) + "]: " +
                               p + " changed since the run started (sha256 differs)");
    e.scenarios.push_back(p);
  }
  e.episodes = sel.at("episodes").get<int>();
  e.threads = record.at("threads").get<int>();
  e.record = 0;
  e.plots = false;
  // a run split over the ranks selects on all of them together; ablate train's ranks each
  // select for their own run
  e.local = !comm::split_training();
  const auto t0 = std::chrono::steady_clock::now();
  json rows = json::array();
  int best = -1;
  double best_mean = -1;
  for (std::size_t i = 0; i < cands.size(); ++i) {
    const Candidate& c = cands[i];
    e.policies = {c.policy};
    e.command_line = "gear train (select: " + c.policy + ")";
    const reports::EvalReport rep = evaluate(e, "train");
    json success = json::object();
    double sum = 0;
    for (std::size_t r = 0; r < rep.policies[0].runs.size(); ++r) {
      for (const auto& m : rep.policies[0].runs[r].metrics) {
        if (m.split != metrics::Split::all) continue;
        success[e.scenarios[r]] = m.success_rate;
        sum += m.success_rate;
      }
    }
    const double mean = sum / static_cast<double>(e.scenarios.size());
    if (mean >= best_mean) {  // ties: the later candidate
      best_mean = mean;
      best = static_cast<int>(i);
    }
    const bool is_final = i + 1 == cands.size();
    rows.push_back({{"k", c.k},
                    {"policy", is_final ? "final" : fs::relative(c.policy, out).string()},
                    {"sha256", harness::sha256_file(c.policy)},
                    {"steps", c.steps},
                    {"wall_s", c.wall_s},
                    {"success", success},
                    {"mean_success", mean}});
    std::cerr << "train: select: " << (is_final ? std::string("final policy") : "snapshot " + std::to_string(c.k))
              << ": mean success " << 100 * mean << " %\n";
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Candidate& chosen = cands[static_cast<std::size_t>(best)];
  const bool chose_final = best + 1 == static_cast<int>(cands.size());
  const json report = {{"what", "the run's policy: the best of the candidates on the scenarios (recipe 'select')"},
                       {"select", sel},
                       {"candidates", rows},
                       {"chosen", {{"k", chosen.k}, {"policy", rows[static_cast<std::size_t>(best)]["policy"]},
                                   {"mean_success", best_mean}}},
                       {"eval_seconds", seconds},
                       {"git_rev", git_rev()}};
  write_text(out / "selection.json.tmp", report.dump(2) + "\n");
  fs::rename(out / "selection.json.tmp", out / "selection.json");
  install_policy(chosen.policy, out);
  std::cout << "train: select: " << (chose_final ? std::string("the final policy") : "snapshot " + std::to_string(chosen.k))
            << " (mean success " << 100 * best_mean << " % on " << e.scenarios.size() << " scenarios, "
            << e.episodes << " episodes each; " << static_cast<int>(seconds + 0.5) << " s) -> "
            << (out / "policy").string() << "\n";
}

// every stage not yet finished, in order; then the whole run's policy, log and curves
void run_stages(const fs::path& out, long long threads_check) {
  json record = read_json(out / "config.json");
  const std::string variant = record.at("variant").get<std::string>();
  const json stages = record.at("stages");
  const int n = static_cast<int>(stages.size());
  const std::int64_t total = record.at("total_steps").get<std::int64_t>();
  Snapshots snaps(out, record.value("snapshots", 0), total);

  Offset off;
  std::string combined = policies::train_log_header() + "\n";
  for (int i = 0; i < n; ++i) {
    const json& s = stages[i];
    const std::string name = s.at("name").get<std::string>();
    const fs::path sdir = out / s.at("dir").get<std::string>();
    const std::string stage = "stage " + std::to_string(i + 1) + "/" + std::to_string(n) + " " + name;
    if (train_run_finished(sdir.string())) {
      Offset end;
      combined += offset_log(sdir / "train_log.csv", off, end);
      off = end;
      continue;
    }
    std::unique_ptr<Trainer> trainer;
    std::string v = variant;
    // a checkpoint, also one left as checkpoint.old by a crash between its renames, or a
    // damaged one (resume_run recovers the first and refuses the second): never thrown away
    if (has_checkpoint(sdir)) {
      if (threads_check > 0 && threads_check != record.at("threads").get<long long>()) {
        throw std::runtime_error("--threads " + std::to_string(threads_check) + " differs from the run's " +
                                 record.at("threads").dump() + ": rows would not match the uninterrupted run");
      }
      trainer = resume_run(sdir, 0, 0, v);
    } else {
      // not started, or stopped before its first checkpoint: nothing to keep
      fs::remove_all(sdir);
      const TrainConfig cfg = policies::train_config_from_json_text(
          s.at("train_config").dump(), (out / "config.json").string(), "stages[" + std::to_string(i) + "]");
      const std::string init = i == 0 ? "" : (out / stages[i - 1].at("dir").get<std::string>() / "policy").string();
      trainer = start_run(variant, cfg, init, record.at("config_file").get<std::string>(), sdir,
                          json{{"stage", {{"index", i}, {"name", name}, {"of", out.string()}}}});
      std::cerr << "train: " << stage << ": started" << (init.empty() ? "" : " from " + init) << "\n";
    }
    // the stage's start in the whole run, for people reading config.json
    record["stages"][i]["start"] = {{"iteration", off.iteration}, {"steps", off.steps}, {"wall_s", off.wall_s}};
    write_text(out / "config.json", record.dump(2) + "\n");
    // the whole run's log so far; this stage's rows are appended as they come
    Offset end;
    combined += offset_log(sdir / "train_log.csv", off, end);
    write_text(out / "train_log.csv", combined);
    std::ofstream log(out / "train_log.csv", std::ios::app | std::ios::binary);
    if (!log) throw std::runtime_error("cannot append to " + (out / "train_log.csv").string());
    snaps.start(end.steps);
    const RowHook hook = [&](const Trainer& t, const TrainLogRow& r) {
      log << policies::format_train_log_row(r) << "\n";
      log.flush();
      if (!log) throw std::runtime_error("cannot write " + (out / "train_log.csv").string());
      if (snaps.on()) snaps.row(t, r, name);
    };
    train_to_end(*trainer, sdir, out, variant, stage, off, hook);
    log.close();
    combined = read_text(out / "train_log.csv");
    off = {off.iteration + trainer->iteration(), off.steps + trainer->steps(), off.wall_s + trainer->last_row().wall_s};
  }
  write_text(out / "train_log.csv", combined);
  const fs::path last_policy = out / stages[n - 1].at("dir").get<std::string>() / "policy";
  reports::write_training_curves({(out / "train_log.csv").string()}, (out / "curves").string(),
                                 variant + " seed " + record.at("seed").dump());
  if (record.contains("select")) {
    select_policy(out, record, last_policy, off.steps, off.wall_s);  // writes DIR/policy last: the run is finished after it
  } else {
    install_policy(last_policy, out);
  }
  std::cout << "train: " << variant << " " << off.steps << " steps in " << n << " stages, " << fmt_duration(off.wall_s)
            << ", policy " << (out / "policy").string() << ", curves in " << (out / "curves").string() << "\n";
}

void start_staged(const TrainArgs& a, policies::TrainRecipe recipe) {
  const fs::path out(a.out);
  if (a.variant.empty()) throw std::runtime_error("--variant is required");
  if (!a.init.empty()) {
    throw std::runtime_error("--init: " + a.config +
                             " is a staged recipe, which starts from fresh weights (to fine-tune a policy, give "
                             "a config without 'stages')");
  }
  if (a.steps > 0) {
    throw std::runtime_error("--steps: " + a.config + " is a staged recipe; its stages[i].total_steps decide");
  }
  std::uint64_t seed = recipe.stages[0].config.seed;
  if (a.seed >= 0) {
    seed = static_cast<std::uint64_t>(a.seed);
    policies::set_run_seed(recipe, seed);
  }
  if (a.threads > 0) policies::set_run_threads(recipe, a.threads);
  if (!a.tasks.empty()) policies::restrict_tasks(recipe, policies::parse_task_list(a.tasks));
  // a bad variant fails here, before anything is written
  policies::make_agent(a.variant, recipe.stages[0].config.agent, seed);
  json select;
  int snapshots = a.snapshots;
  if (recipe.select.on) {
    if (a.snapshots > 0 && a.snapshots != recipe.select.snapshots) {
      throw std::runtime_error("--snapshots " + std::to_string(a.snapshots) + ": " + a.config +
                               " chooses among select.snapshots = " + std::to_string(recipe.select.snapshots));
    }
    if (!a.tasks.empty()) {
      throw std::runtime_error("--tasks: " + a.config + " chooses its policy on all its select.scenarios");
    }
    snapshots = recipe.select.snapshots;
    select = select_record(recipe, a.config);
  }
  std::vector<const TrainConfig*> stage_configs;
  for (const policies::TrainStage& st : recipe.stages) stage_configs.push_back(&st.config);
  check_snapshot_count(snapshots, stage_configs, recipe.select.on ? a.config + ": select.snapshots" : "--snapshots");

  json record;
  record["variant"] = a.variant;
  record["seed"] = seed;
  record["threads"] = recipe.stages[0].config.threads;
  record["git_rev"] = git_rev();
  record["build"] = build_record();
  record["config_file"] = a.config;
  record["config_sha256"] = harness::sha256_file(a.config);
  record["total_steps"] = recipe.total_steps();
  if (snapshots > 0) record["snapshots"] = snapshots;
  if (!select.is_null()) record["select"] = select;
  record["stages"] = stage_records(recipe);
  record["resumed"] = json::array();
  fs::create_directories(out);
  write_text(out / "config.json", record.dump(2) + "\n");
  run_stages(out, 0);
}

}  // namespace

// ---- reading a run's record (read_run_record) ----
namespace {

// a key of a record: its name, the json type test it must pass, what to say if not
using JsonIs = bool (json::*)() const noexcept;
struct RecordKey {
  const char* key;
  JsonIs is;
  const char* expected;
  bool optional;
};

void check_keys(const json& obj, const std::string& prefix, const std::vector<RecordKey>& keys,
                const fs::path& path) {
  if (!obj.is_object())
    throw std::runtime_error(path.string() + ": " + (prefix.empty() ? "(top level)" : prefix) + ": expected an object");
  for (const RecordKey& k : keys) {
    const std::string where = prefix.empty() ? k.key : prefix + "." + k.key;
    if (!obj.contains(k.key)) {
      if (k.optional) continue;
      throw std::runtime_error(path.string() + ": missing key '" + where + "'");
    }
    if (!(obj.at(k.key).*k.is)())
      throw std::runtime_error(path.string() + ": key '" + where + "' = " + harness::json_excerpt(obj.at(k.key)) +
                               ": expected " + k.expected);
  }
}

void check_variant_name(const json& record, const fs::path& path) {
  try {
    policies::variant_spec(record.at("variant").get<std::string>());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path.string() + ": key 'variant': " + e.what());
  }
}

void check_run_record(const json& r, const fs::path& path) {
  check_keys(r, "",
             {{"variant", &json::is_string, "a variant name", false},
              {"train_config", &json::is_object, "an object (the resolved training config)", false},
              {"init", &json::is_object, "an object", true},
              {"config_file", &json::is_string, "a path", true},
              {"config_sha256", &json::is_string, "a sha256", true},
              {"git_rev", &json::is_string, "a revision", true},
              {"snapshots", &json::is_number_integer, "an integer", true},
              {"snapshot_total_steps", &json::is_number_integer, "an integer", true},
              {"resumed", &json::is_array, "a list", true}},
             path);
  check_variant_name(r, path);
}

void check_staged_record(const json& r, const fs::path& path) {
  check_keys(r, "",
             {{"variant", &json::is_string, "a variant name", false},
              {"seed", &json::is_number_integer, "an integer", false},
              {"threads", &json::is_number_integer, "an integer", false},
              {"total_steps", &json::is_number_integer, "an integer", false},
              {"config_file", &json::is_string, "a path", false},
              {"config_sha256", &json::is_string, "a sha256", false},
              {"git_rev", &json::is_string, "a revision", true},
              {"build", &json::is_object, "an object", true},
              {"stages", &json::is_array, "a list of stages", false},
              {"snapshots", &json::is_number_integer, "an integer", true},
              {"select", &json::is_object, "an object", true},
              {"resumed", &json::is_array, "a list", true},
              {"recipe_changed", &json::is_array, "a list", true}},
             path);
  check_variant_name(r, path);
  const json& stages = r.at("stages");
  if (stages.empty()) throw std::runtime_error(path.string() + ": key 'stages': expected at least one stage");
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const std::string where = "stages[" + std::to_string(i) + "]";
    check_keys(stages[i], where,
               {{"name", &json::is_string, "a name", false},
                {"dir", &json::is_string, "a folder inside the run", false},
                {"train_config", &json::is_object, "an object (the resolved training config)", false}},
               path);
    const fs::path dir(stages[i].at("dir").get<std::string>());
    if (dir.empty() || dir.is_absolute() || *dir.begin() == "..")
      throw std::runtime_error(path.string() + ": key '" + where + ".dir' = " + stages[i].at("dir").dump() +
                               ": expected a folder inside the run");
  }
}

}  // namespace

json read_run_record(const fs::path& config_json) {
  json r = read_json(config_json);
  if (r.is_object() && r.contains("stages"))
    check_staged_record(r, config_json);
  else
    check_run_record(r, config_json);
  return r;
}

// its git_rev is the record's "git_rev" too, kept there for older readers
json build_record() { return reports::build_json(reports::this_build(git_rev())); }

json select_record(const policies::TrainRecipe& recipe, const std::string& config_path) {
  json select = {{"episodes", recipe.select.episodes}, {"stage", recipe.select.stage}, {"scenarios", json::array()}};
  for (std::size_t i = 0; i < recipe.select.scenarios.size(); ++i) {
    const std::string& p = recipe.select.scenarios[i];
    try {
      harness::load_scenario(p);
    } catch (const std::exception& e) {
      throw std::runtime_error(config_path + ": select.scenarios[" + std::to_string(i) + "]: " + e.what());
    }
    select["scenarios"].push_back({{"path", p}, {"sha256", harness::sha256_file(p)}});
  }
  return select;
}

json stage_records(const policies::TrainRecipe& recipe) {
  json stages = json::array();
  for (std::size_t i = 0; i < recipe.stages.size(); ++i) {
    const policies::TrainStage& s = recipe.stages[i];
    stages.push_back({{"name", s.name},
                      {"dir", "stages/" + std::to_string(i) + "-" + s.name},
                      {"train_config", json::parse(policies::train_config_to_json_text(s.config))}});
  }
  return stages;
}

bool train_run_finished(const std::string& dir) {
  return fs::exists(fs::path(dir) / "policy") && fs::exists(fs::path(dir) / "config.json");
}

bool has_checkpoint(const fs::path& dir) {
  return fs::exists(dir / "checkpoint") || fs::exists(dir / "checkpoint.old" / "trainer.json");
}

// the start's command line with --resume added continues the run: a --seed or --snapshots
// equal to the run's is dropped here (a different one is refused)
TrainArgs as_resumed(TrainArgs a, const json& record, const fs::path& config_path) {
  const json& seed = record.contains("stages") ? record.at("seed") : record.at("train_config").value("seed", json());
  if (a.seed >= 0) {
    if (!seed.is_number_unsigned() || seed.get<std::uint64_t>() != static_cast<std::uint64_t>(a.seed))
      throw std::runtime_error("--seed " + std::to_string(a.seed) + " differs from the run's " + seed.dump() + " (" +
                               config_path.string() + ")");
    a.seed = -1;
  }
  if (a.snapshots > 0) {
    if (record.value("snapshots", 0) != a.snapshots)
      throw std::runtime_error("--snapshots " + std::to_string(a.snapshots) + " differs from the run's " +
                               std::to_string(record.value("snapshots", 0)) + " (" + config_path.string() + ")");
    a.snapshots = 0;
  }
  return a;
}

void run_train(const TrainArgs& args) {
  const fs::path out(args.out);
  if (!args.variant.empty()) {
    try {
      policies::variant_spec(args.variant);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("--variant: ") + e.what());
    }
  }
  reports::check_out_path(args.out);
  if (args.resume) {
    const fs::path config_path = out / "config.json";
    if (!fs::exists(config_path)) throw std::runtime_error(config_path.string() + ": no run to resume");
    const RunLock lock(out);
    json record = read_run_record(config_path);
    check_resume_config(record, args, config_path);
    const TrainArgs a = as_resumed(args, record, config_path);
    if (!record.contains("stages")) return run_single(a);
    // every stage's config before anything is written (run_stages reads them again)
    for (std::size_t i = 0; i < record["stages"].size(); ++i)
      policies::train_config_from_json_text(record["stages"][i]["train_config"].dump(), config_path.string(),
                                            "stages[" + std::to_string(i) + "]");
    if (!a.tasks.empty() || a.steps > 0) {  // (--seed and --snapshots: as_resumed)
      throw std::runtime_error("--tasks and --steps cannot change on --resume of a staged run (" +
                               config_path.string() + " decides)");
    }
    if (a.threads > 0 && a.threads != record.at("threads").get<int>()) {
      throw std::runtime_error("--threads " + std::to_string(a.threads) + " differs from the run's " +
                               record.at("threads").dump() + ": rows would not match the uninterrupted run");
    }
    const std::string saved = record.at("variant").get<std::string>();
    if (!a.variant.empty() && a.variant != saved) {
      throw std::runtime_error("--variant " + a.variant + " differs from the run's " + saved + " (" +
                               config_path.string() + ")");
    }
    record["resumed"].push_back({{"git_rev", git_rev()}, {"build", build_record()}});
    write_text(config_path, record.dump(2) + "\n");
    return run_stages(out, a.threads);
  }
  const TrainArgs& a = args;
  check_out_dir_free(out);
  policies::TrainRecipe recipe = policies::load_train_recipe(a.config);
  const RunLock lock(out);
  check_out_dir_free(out);  // again under the lock: a run started beside this call
  if (!recipe.staged) return run_single(a);
  start_staged(a, std::move(recipe));
}

}  // namespace gear::cli
