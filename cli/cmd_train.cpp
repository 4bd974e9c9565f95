// gear train: PPO training of one variant (policies/trainer.h) with a training config or a
// staged recipe into a run directory (layout and resume: cli/train_run.h); --init starts a
// one-stage run from a trained policy instead of fresh weights (fine-tuning, recorded in
// config.json). Under mpirun -np K, one run trained data-parallel over the ranks
// (docs/scaling.md). Also gear curves: the training-curve PNGs of one or more train_log.csv
// files (seeds of one variant and one recipe).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cli/commands.h"
#include "cli/text_file.h"
#include "cli/train_run.h"
#include "comm/comm.h"
#include "harness/sha256.h"
#include "reports/training_curves.h"

namespace gear::cli {

namespace {

// gear curves averages seeds of one experiment: several logs must come from run folders
// (config.json beside each) of one variant and one recipe (the config file's SHA-256, or
// the same resolved config when there was no file)
void check_same_run(const std::vector<std::string>& logs) {
  if (logs.size() < 2) return;
  std::string first_id, first_name, first_log;
  for (const auto& log : logs) {
    const auto cfg = std::filesystem::path(log).parent_path() / "config.json";
    std::ifstream in(cfg);
    if (!in)
      throw std::runtime_error(log + ": no config.json beside it: cannot tell its variant and recipe "
                               "(gear curves averages seeds of one variant and one recipe)");
    // identity: variant + the recipe file's SHA-256 (its path only names it), or the
    // resolved config without the seed when there was no file
    std::string id, name;
    try {
      const nlohmann::json j = nlohmann::json::parse(in);
      const std::string variant = j.at("variant").get<std::string>();
      if (j.contains("config_sha256")) {
        const std::string sha = j.at("config_sha256").get<std::string>();
        id = variant + "|" + sha;
        name = variant + " with recipe " + j.value("config_file", std::string("?")) + " (sha256 " +
               sha.substr(0, 12) + ")";
      } else {
        nlohmann::json c = j.value("train_config", nlohmann::json::object());
        if (c.is_object()) c.erase("seed");
        const std::string sha = harness::sha256_hex(c.dump());
        id = variant + "|" + sha;
        name = variant + " with config " + sha.substr(0, 12);
      }
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(cfg.string() + ": not a run's config.json: " + e.what());
    }
    if (first_id.empty()) {
      first_id = id;
      first_name = name;
      first_log = log;
    } else if (id != first_id) {
      throw std::runtime_error(log + " is " + name + ", " + first_log + " is " + first_name +
                               ": gear curves averages seeds of one variant and one recipe");
    }
  }
}

}  // namespace
namespace {

namespace fs = std::filesystem;

// under mpirun: one data-parallel run (policies/trainer.h). Every rank runs the same
// trainer; rank 0 writes --out, the others an identical private copy that is discarded
// (on --resume copied from --out first, before any rank starts).
void run_train_on_ranks(const TrainArgs& a) {
  if (!a.init.empty()) require_file("--init", a.init);
  if (comm::size() == 1) return run_train(a);
  comm::set_split_training(true);
  TrainArgs mine = a;
  fs::path scratch;
  if (comm::rank() != 0) {
    scratch = fs::temp_directory_path() /
              ("gear-train-rank" + std::to_string(comm::rank()) + "-" + std::to_string(::getpid()));
    fs::remove_all(scratch);
    fs::create_directories(scratch);
    mine.out = (scratch / "run").string();
    if (a.resume && fs::exists(a.out)) fs::copy(a.out, mine.out, fs::copy_options::recursive);
  }
  comm::allgather("");  // every copy is taken before rank 0 touches --out
  run_train(mine);
  if (!scratch.empty()) fs::remove_all(scratch);
}

}  // namespace

namespace {

// curves --out: a new folder, or one that holds only the figures curves writes (a run's
// curves/ folder): its PNGs are replaced, nobody else's files mixed with them
void check_curves_out(const std::string& out) {
  const fs::path dir(out);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw std::runtime_error("--out " + out + ": not a folder");
  if (!fs::is_directory(dir, ec)) return;
  const std::set<std::string> ours{"return_vs_steps.png", "success_vs_steps.png", "return_vs_wall.png",
                                   "success_vs_wall.png", "diagnostics.png"};
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!ours.count(e.path().filename().string()))
      throw std::runtime_error("--out " + out + ": holds " + e.path().filename().string() +
                               ", not only training curves: give a new or a curves folder");
  }
}

}  // namespace

void add_train(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand("train", "PPO training of one variant into --out DIR");
  cmd->add_option("--variant", args->variant, "variant name (gear variants)");
  cmd->add_option("--tasks", args->tasks, "comma-separated subset of hover,flip,roll,rotate (default: all)")
      ->check(kNonEmpty);
  cmd->add_option("--steps", args->steps, "total env steps (overrides total_steps)")->check(CLI::Range(1LL, 1000000000000LL));
  cmd->add_option("--seed", args->seed, "run seed in [0, 9.2e18] (overrides seed)")->check(CLI::Range(0.0, 9.2e18));
  cmd->add_option("--config", args->config, "training config JSON")->capture_default_str();
  cmd->add_option("--threads", args->threads, "worker threads (overrides threads)")->check(CLI::Range(1, 256));
  cmd->add_option("--out", args->out, "run directory")->required()->check(kNonEmpty);
  cmd->add_flag("--resume", args->resume, "continue the run in --out from its last checkpoint");
  cmd->add_option("--snapshots", args->snapshots, "save K evenly spaced policy snapshots in DIR/snapshots/")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--init", args->init, "start from this policy (same variant and sizes): fine-tuning")
      ->excludes("--resume");
  cmd->callback([args, cmd] {
    args->config_given = cmd->get_option("--config")->count() > 0;
    run_train_on_ranks(*args);
  });

  auto cargs = std::make_shared<std::pair<std::vector<std::string>, std::string>>();
  auto* curves = app.add_subcommand("curves", "training-curve PNGs from train_log.csv files (seeds -> 95% CI)");
  curves->add_option("--log", cargs->first, "train_log.csv (repeat for seeds)")->required();
  curves->add_option("--out", cargs->second, "output directory")->required()->check(kNonEmpty);
  curves->callback([cargs] {
    for (const auto& log : cargs->first) require_file("--log", log);
    check_same_run(cargs->first);
    check_curves_out(cargs->second);
    const auto pngs = reports::write_training_curves(cargs->first, cargs->second, "");
    for (const auto& p : pngs) std::cout << p << "\n";
  });
}

}  // namespace gear::cli
