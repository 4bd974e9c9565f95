// Running a training recipe into a run directory: what `gear train` and `gear ablate
// train` share (cli/cmd_train.cpp, cli/cmd_ablate.cpp).
//
// One-stage config: DIR/config.json (everything to reproduce it), DIR/train_log.csv,
// DIR/checkpoint/ (latest segment start), DIR/policy, DIR/curves/*.png.
// Staged recipe (policies/train_recipe.h): each stage is such a run in
// DIR/stages/<i>-<name>/, started from the previous stage's policy; DIR/config.json lists
// the stages with their resolved configs and where each starts (steps, wall seconds);
// DIR/train_log.csv is the stages' logs end to end (iteration, steps and wall_s continued
// across stages); DIR/policy is the last stage's (or the selection's, below). --resume finds the first unfinished
// stage and continues it from its checkpoint (or starts it from the previous policy).
// Optional snapshots: DIR/snapshots/snap<k>.policy (+ .json: steps, wall_s, stage) at
// every k/K of the whole run's steps, for time-to-quality curves. A recipe's `select`
// makes DIR/policy the best of its candidates on its scenarios (DIR/selection.json).
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "policies/train_recipe.h"

namespace gear::cli {

struct TrainArgs {
  std::string variant, tasks, config = "policies/configs/gear.json", out;
  std::string init;  // warm start: a policy file of the same variant and architecture
  long long steps = 0;
  long long seed = -1;
  int threads = 0;
  int snapshots = 0;  // K evenly spaced policy snapshots over the run (0: none)
  bool resume = false;
  bool config_given = false;  // --config named on the command line (not the default)
};

// throws with a message naming the file and key at fault; writes nothing before every
// input has been checked
void run_train(const TrainArgs& a);

// snapshot k of the run in DIR: DIR/snapshots/snap<k><ext>, ext ".policy" or ".json"
inline std::filesystem::path snapshot_file(const std::filesystem::path& run, int k, const char* ext) {
  return run / "snapshots" / ("snap" + std::to_string(k) + ext);
}

// the build and the machine this process runs on, as config.json records them (a run's
// start, each resumed part, each recipe change): rows repeat bit for bit only with the same
// build on the same kind of CPU and the same --threads (docs/training.md)
nlohmann::json build_record();

// DIR/config.json of a run (one-stage or staged), read and checked: the keys that --resume
// and gear ablate read must have their types (a missing or mistyped key, an unknown
// variant, a stage folder outside the run: one error naming the file and the key)
nlohmann::json read_run_record(const std::filesystem::path& config_json);

// true when DIR holds a finished run (its policy written after the last stage)
bool train_run_finished(const std::string& dir);

// true when DIR (a run or a stage folder) holds a checkpoint that --resume continues from
// or refuses as damaged: a checkpoint/, or the checkpoint.old a crash between its renames
// left; such a folder is never thrown away
bool has_checkpoint(const std::filesystem::path& dir);

// what DIR/config.json records of a staged recipe: its stages (name, dir, resolved
// train_config) and its `select` (episodes, stage, scenarios with sha256; every scenario
// is loaded, a bad one throws naming config_path and select.scenarios[i])
nlohmann::json stage_records(const policies::TrainRecipe& recipe);
nlohmann::json select_record(const policies::TrainRecipe& recipe, const std::string& config_path);

}  // namespace gear::cli
