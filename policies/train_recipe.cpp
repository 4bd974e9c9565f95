// Training recipes (policies/train_recipe.h): run-level overrides applied to every stage.
#include "policies/train_recipe.h"

#include "physics/rng.h"

namespace gear::policies {

std::int64_t TrainRecipe::total_steps() const {
  std::int64_t n = 0;
  for (const TrainStage& s : stages) n += s.config.total_steps;
  return n;
}

std::uint64_t stage_seed(std::uint64_t run_seed, int stage) {
  if (stage == 0) return run_seed;
  return Rng::stream(run_seed, static_cast<std::uint64_t>(stage)).next() >> 1;
}

void set_run_seed(TrainRecipe& r, std::uint64_t seed) {
  for (std::size_t i = 0; i < r.stages.size(); ++i) r.stages[i].config.seed = stage_seed(seed, static_cast<int>(i));
}

void set_run_threads(TrainRecipe& r, int threads) {
  for (TrainStage& s : r.stages) {
    s.config.threads = threads;
    validate(s.config);
  }
}

void restrict_tasks(TrainRecipe& r, const std::vector<harness::Task>& tasks) {
  for (TrainStage& s : r.stages) restrict_tasks(s.config, tasks);
}

}  // namespace gear::policies
