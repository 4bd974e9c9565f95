// A training recipe: one or more stages run one after the other, each a full TrainConfig,
// each starting from the previous stage's final agent (weights, normaliser and Adam state;
// as `gear train --init` does). A plain training config is a recipe of one stage.
//
// File format (policies/configs/README.md): a training config with a `stages` list. The
// top-level keys are shared by every stage; each stage is an object with a `name`, its own
// `total_steps` (env steps of that stage) and any training-config keys, which override the
// shared ones for that stage alone (object keys merge, other values replace):
//   {"ppo": {...}, "agent": {...},
//    "stages": [{"name": "base", "total_steps": 60000000},
//               {"name": "finetune", "total_steps": 40000000, "agent": {"mirror": true}}]}
// Stages share the network shape (agent.hidden, layers, film_hidden) and the run-level keys
// (seed, threads) and so may not set them; the top level may not set total_steps.
// Optional `select` (staged recipes only; docs/training.md, candidate 5): the run keeps
// `snapshots` evenly spaced snapshots, and its policy is the one of the named stage's
// snapshots before the last, or the final policy, with the highest mean success rate on
// the scenarios (`episodes` each; ties go to the later one):
//   "select": {"scenarios": ["scenarios/validation/hover.json", ...], "episodes": 256,
//              "snapshots": 10, "stage": "finetune"}
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "policies/train_config.h"

namespace gear::policies {

struct TrainStage {
  std::string name;    // [a-z0-9_-]+, unique within the recipe
  TrainConfig config;  // resolved: shared keys with the stage's overrides applied
};

// choosing the run's policy among its snapshots (the recipe's `select`)
struct SnapshotSelect {
  bool on = false;
  std::vector<std::string> scenarios;  // as written in the recipe (repo-relative paths)
  int episodes = 256;                  // per scenario
  int snapshots = 10;                  // K snapshots the run keeps
  std::string stage;                   // the stage whose snapshots are candidates
};

struct TrainRecipe {
  std::vector<TrainStage> stages;  // at least one
  bool staged = false;             // the file had a `stages` list (else: one plain config)
  SnapshotSelect select;

  std::int64_t total_steps() const;
};

// the seed stage i trains with: the run seed for stage 0, a stream of it for the others
// (so that stage 1 of seed S does not replay the env draws of stage 0 of another seed)
std::uint64_t stage_seed(std::uint64_t run_seed, int stage);

// apply run-level overrides (from the command line) to every stage; validates again
void set_run_seed(TrainRecipe& r, std::uint64_t seed);
void set_run_threads(TrainRecipe& r, int threads);
void restrict_tasks(TrainRecipe& r, const std::vector<harness::Task>& tasks);

// strict, like load_train_config: an empty stage list, an unknown key, a missing or
// non-positive total_steps, a duplicate name, a shape that differs between stages throw
// TrainConfigError naming the file and the key path (e.g. "f.json: stages[1].ppo.epochs: ...")
TrainRecipe load_train_recipe(const std::string& path);
TrainRecipe train_recipe_from_json_text(const std::string& text, const std::string& source);

}  // namespace gear::policies
