// gear bench train: what one training recipe costs. Runs PPO iterations of one variant with
// one stage of a config (fresh weights, nothing written) for about --seconds and prints
// env-steps/s of the rollout (Bullet + inference + teacher), of the update (PPO epochs)
// and overall, as the last stdout line in JSON, so recipes can be compared side by side.
// The first iteration (allocation, page faults) is a warm-up and not counted.
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/commands.h"
#include "policies/agent.h"
#include "policies/train_recipe.h"
#include "policies/trainer.h"

namespace gear::cli {

namespace {

struct BenchTrainOptions {
  std::string variant = "emlp-multihead-film", config, stage;
  double seconds = 60.0;
  int threads = 0;  // 0: the config's
};

void run_bench_train(const BenchTrainOptions& o) {
  if (!(o.seconds > 0.0)) throw std::invalid_argument("--seconds = " + std::to_string(o.seconds) + " (expected > 0)");
  const policies::TrainRecipe recipe = policies::load_train_recipe(o.config);
  const policies::TrainStage* stage = &recipe.stages[0];
  if (!o.stage.empty()) {
    stage = nullptr;
    for (const auto& s : recipe.stages)
      if (s.name == o.stage) stage = &s;
    if (!stage) throw std::invalid_argument(o.config + ": --stage " + o.stage + ": no stage of that name");
  }
  policies::TrainConfig cfg = stage->config;
  if (o.threads > 0) cfg.threads = o.threads;
  cfg.log_every = 1;
  cfg.checkpoint_every = 1 << 30;  // one segment: no env restarts inside the benchmark
  cfg.total_steps = std::int64_t(1) << 50;
  policies::validate(cfg);
  policies::Trainer trainer(cfg, policies::make_agent(o.variant, cfg.agent, cfg.seed));

  trainer.iterate();  // warm-up
  double rollout_s = 0, update_s = 0;
  int iterations = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0;
  while (elapsed < o.seconds || iterations < 2) {
    trainer.iterate();
    rollout_s += trainer.last_row().rollout_s;
    update_s += trainer.last_row().update_s;
    ++iterations;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double steps = double(iterations) * double(cfg.steps_per_iteration());
  std::fprintf(stderr, "bench train: %s, %s stage %s: %d iterations of %lld steps in %.1f s\n", o.variant.c_str(),
               o.config.c_str(), stage->name.c_str(), iterations, (long long)cfg.steps_per_iteration(), elapsed);
  std::printf(
      "{\"bench\": \"train\", \"variant\": \"%s\", \"config\": \"%s\", \"stage\": \"%s\", \"threads\": %d, "
      "\"hidden\": %d, \"epochs\": %d, \"minibatches\": %d, \"n_envs\": %d, \"rollout_steps\": %d, "
      "\"iterations\": %d, \"seconds\": %.3f, \"rollout_s_per_iteration\": %.4f, \"update_s_per_iteration\": %.4f, "
      "\"rollout_env_steps_per_s\": %.0f, \"update_env_steps_per_s\": %.0f, \"env_steps_per_s\": %.0f, "
      "\"wall_env_steps_per_s\": %.0f, \"git_rev\": \"%s\"}\n",
      o.variant.c_str(), o.config.c_str(), stage->name.c_str(), cfg.threads, cfg.agent.hidden, cfg.ppo.epochs,
      cfg.ppo.minibatches, cfg.ppo.n_envs, cfg.ppo.rollout_steps, iterations, elapsed, rollout_s / iterations,
      update_s / iterations, steps / rollout_s, steps / update_s, steps / (rollout_s + update_s), steps / elapsed,
      git_rev());
}

}  // namespace

void add_bench_train(CLI::App& bench) {
  auto opts = std::make_shared<BenchTrainOptions>();
  auto* cmd = bench.add_subcommand("train", "PPO training throughput of one variant and config (rollout, update)");
  cmd->add_option("--variant", opts->variant, "variant name (gear variants)")->capture_default_str();
  cmd->add_option("--config", opts->config, "training config or staged recipe JSON")->required();
  cmd->add_option("--stage", opts->stage, "stage of a recipe (default: the first)");
  cmd->add_option("--seconds", opts->seconds, "timed duration (s), after one warm-up iteration")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 3600.0));
  cmd->add_option("--threads", opts->threads, "worker threads (default: the config's)")->check(CLI::Range(1, 256));
  cmd->callback([opts] { run_bench_train(*opts); });
}

}  // namespace gear::cli
