// Everything a PPO training run depends on (SPEC §7), as one plain struct read from JSON
// (policies/train_config_json.cpp). Defaults are ours; where the paper states a value it
// is noted ("paper:"). The paper gives only: PPO, 2048 parallel environments, noisy actor
// / clean critic observations, per-episode randomisation with a widening curriculum, and
// termination below a safety altitude or at the horizon. Everything else follows
// rl_games' IsaacGym PPO defaults, scaled to this CPU.
#pragma once
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "harness/command.h"
#include "harness/train_tasks.h"
#include "policies/agent.h"
#include "policies/ppo_math.h"

namespace gear::policies {

struct TrainConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct PpoConfig {
  int n_envs = 2048;         // parallel environments (paper: 2048)
  int rollout_steps = 32;    // policy steps per env per iteration (rl_games horizon_length)
  int epochs = 4;            // passes over each rollout (rl_games mini_epochs)
  int minibatches = 4;       // minibatches per epoch (n_envs·rollout_steps divisible by it)
  std::array<double, harness::kTaskCount> gamma{0.99, 0.99, 0.99, 0.99};  // per task
  double lambda = 0.95;      // GAE λ (rl_games tau)
  PpoLossConfig loss;        // clip, value clip, coefficients (policies/ppo_math.h)
  double max_grad_norm = 1.0;  // global gradient-norm clip over actor and critic
  bool normalize_value = true;  // per-task running mean/std of value targets (one per head)
  double reward_scale = 1.0;  // rewards × this before GAE (logs show unscaled returns)
  // subtracted from the reward of a step that ends its episode by termination (crash_low,
  // nan, spin_out; not the horizon). Not in the paper (0 there): with the product-of-kernels
  // reward a falling drone still earns ~1 per step, so a crash costs almost nothing and
  // "spin at the commanded rate with zero thrust and fall" is a local optimum of Flip and
  // Roll. Logs show returns without it.
  double termination_penalty = 0.0;
  // the penalty rises linearly from 0 over this fraction of the run (0: full from step 0),
  // so that the rotation is learned before survival is asked for: with the full penalty
  // from the start a fresh policy learns to hover in place, which earns nothing on Flip but
  // never crashes, and stays there
  double termination_penalty_ramp = 0.0;
  // floor of the action noise σ (ours, not the paper's; 0: off): after every optimiser step
  // and before every rollout each log σ below log(min_action_std) is raised to it. The
  // entropy bonus has no level it settles at (with a large entropy_coef σ grows without
  // bound once the surrogate stops holding it); this holds σ at least here, whatever the
  // objective's pull (docs/training.md, candidates 9-14). JSON: one number for all four
  // actions, or {"thrust": f, "rates": r} (the collective thrust; the three body rates)
  struct ActionStdFloor {
    double thrust = 0.0, rates = 0.0;
    bool on() const { return thrust > 0 || rates > 0; }
  } min_action_std;
};

// level(progress) = start + (end − start) · min(1, progress / ramp_fraction), with
// progress = env steps / total steps; VecEnv::set_curriculum at every iteration
struct CurriculumConfig {
  double start = 0.2;        // level at step 0 (paper: ranges "expand progressively")
  double end = 1.0;          // level reached after ramp_fraction of the run
  double ramp_fraction = 0.5;
};

// Teacher guidance (ours, not the paper's; off by default): while progress < until, the
// actor's mean is also pulled towards the `geometric` controller's action on the same
// (noisy) actor observation, L_g = coef(progress) · ½ · mean ‖μ(o) − a_geometric(o)‖²,
// coef falling linearly from `coef` to 0 at progress `until` (until > 1: the run ends
// with coef · (1 − 1/until) > 0). The states come from the student's own rollouts
// (DAgger-style) and the PPO objective is unchanged; past `until` PPO trains alone. Why: from scratch, Flip and Roll end in a local optimum
// — spin at the commanded rate with zero thrust and fall — that neither an entropy bonus
// nor a crash penalty got out of within our budget (docs/training.md); the controller
// shows the phase-locked thrust that keeps altitude while turning.
// `tasks` scales the weight per task (1 each by default): the teacher's hover and rotate
// laws track the same reference the reward scores, its flip is a scripted turn that does
// not follow the 0.5 m loop (harness/geometric_controller.h), so a fine-tune may want it
// weaker there.
struct GuideConfig {
  double coef = 0.0;   // 0: off
  double until = 0.3;  // progress at which the weight reaches 0 (> 1: still on at the end)
  std::array<double, harness::kTaskCount> tasks{1.0, 1.0, 1.0, 1.0};  // per-task factor
};

struct TrainConfig {
  std::uint64_t seed = 1;
  int threads = 2;                     // rollout + update worker threads (and VecEnv's)
  std::int64_t total_steps = 200'000'000;  // env steps (policy steps summed over envs)
  int log_every = 1;                   // iterations per train_log.csv row
  int checkpoint_every = 100;          // iterations per checkpoint (and env restart)
  PpoConfig ppo;
  LrConfig lr;
  CurriculumConfig curriculum;
  GuideConfig guide;
  harness::TrainTasks tasks;           // weights, commands, starts, noise, randomisation
  std::string preset = "gear_fpv";     // tasks.nominal = physics::preset(preset)
  AgentConfig agent;                   // network sizes (policies/agent.h)

  std::int64_t steps_per_iteration() const {
    return static_cast<std::int64_t>(ppo.n_envs) * ppo.rollout_steps;
  }
};

// throws TrainConfigError naming the field and value
void validate(const TrainConfig& c);

// termination penalty at a given progress ∈ [0, 1] (ramped, see PpoConfig)
double termination_penalty(const PpoConfig& p, double progress);
// guidance weight at a given progress ∈ [0, 1] (GuideConfig)
double guide_coef(const GuideConfig& g, double progress);
// curriculum level at a given progress ∈ [0, 1]
double curriculum_level(const CurriculumConfig& c, double progress);

// restrict training to a subset of tasks: the others get weight 0 (an empty list or a
// weight that ends up all zero throws TrainConfigError)
void restrict_tasks(TrainConfig& c, const std::vector<harness::Task>& tasks);
// "hover,flip" -> tasks; throws TrainConfigError on an unknown name
std::vector<harness::Task> parse_task_list(const std::string& csv);

// JSON (policies/train_config_json.cpp). Loading is strict: unknown keys, wrong types and
// out-of-range values throw TrainConfigError naming the file and the key path; missing
// keys keep their defaults. Saving writes every field (the resolved config).
TrainConfig load_train_config(const std::string& path);
// the file's text; throws TrainConfigError naming it when it cannot be read
std::string read_train_config_text(const std::string& path);
// key_prefix is put before every key path in messages (a recipe's "stages[1]")
TrainConfig train_config_from_json_text(const std::string& text, const std::string& source,
                                        const std::string& key_prefix = "");
std::string train_config_to_json_text(const TrainConfig& c);
// a written config as this build writes it (read strictly, then written again), so that two
// renderings of one config compare equal whichever build wrote them (a key this build
// omits at its default, a number it writes as an object); throws as the reader does
std::string canonical_train_config_text(const std::string& text, const std::string& source);

}  // namespace gear::policies
