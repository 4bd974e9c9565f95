// Trainer internals shared by its .cpp files (loop, log, checkpoint): the row being
// accumulated and the tags of the derived random streams. Not part of the API.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "harness/vec_env.h"
#include "policies/ppo_math.h"
#include "policies/trainer.h"

namespace gear::policies {

// tags of the streams derived from the run seed (policies/trainer.h)
inline constexpr std::uint64_t kTagEnv = 1, kTagNoise = 2, kTagShuffle = 3;
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t tag, std::uint64_t index);

// sums over the iterations since the last log row
struct Trainer::Accum {
  std::int64_t iterations = 0, steps = 0, minibatches = 0;
  double rollout_s = 0, update_s = 0, cpu_s = 0;
  double policy = 0, value = 0, entropy = 0, kl = 0, clip_frac = 0, grad_norm = 0, action_std = 0;
  double guide = 0;
  std::array<std::int64_t, harness::kTaskCount> episodes{};
  std::array<double, harness::kTaskCount> ret{}, success{}, length{}, error{};

  void add_episodes(const std::vector<harness::FinishedEpisode>& eps) {
    for (const harness::FinishedEpisode& e : eps) {
      const int k = static_cast<int>(e.task);
      episodes[k] += 1;
      ret[k] += e.ret;
      success[k] += e.success ? 1.0 : 0.0;
      length[k] += e.steps;
      error[k] += e.error;
    }
  }
  void add_minibatch(const PpoLossTerms& t, double grad, double guide_loss) {
    minibatches += 1;
    guide += guide_loss;
    policy += t.policy;
    value += t.value;
    entropy += t.entropy;
    kl += t.kl;
    clip_frac += t.clip_frac;
    grad_norm += grad;
  }
};

}  // namespace gear::policies
