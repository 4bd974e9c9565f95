// The pure mathematics of PPO (SPEC §7), free of networks and environments so that it
// can be tested by hand and by finite differences: generalised advantage estimation with
// terminated and truncated episodes kept apart, per-task advantage normalisation, the
// clipped surrogate + (clipped) value + entropy + action-bound loss with its exact
// gradients, the Gaussian KL used by the adaptive learning rate, and running statistics.
//
// Buffers are time-major: element (e, t) of an N × T matrix is env e at rollout step t,
// and flattened sample index t·N + e (the column order of the rollout buffer).
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "harness/command.h"

namespace gear::policies {

using MatrixXu8 = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>;

// --- GAE ---
// δ_t = r_t + γ·V_next − V(s_t), A_t = δ_t + γλ·c_t·A_{t+1}, with
//   terminated: V_next = 0 (no bootstrap), c_t = 0;
//   truncated: V_next = final_value (critic on the episode's final state), c_t = 0;
//   otherwise: V_next = V(s_{t+1}) (last_value after the final step), c_t = 1.
// γ is per task: the task of env e's episode at step t. returns = advantages + values.
struct GaeInput {
  const Eigen::MatrixXf* reward = nullptr;       // N × T
  const Eigen::MatrixXf* value = nullptr;        // N × T, V(s_t)
  const Eigen::VectorXf* last_value = nullptr;   // N, V(s_T)
  const Eigen::MatrixXf* final_value = nullptr;  // N × T, read only where truncated
  const MatrixXu8* terminated = nullptr;         // N × T
  const MatrixXu8* truncated = nullptr;          // N × T
  const Eigen::MatrixXi* task = nullptr;         // N × T, task index
};
// throws std::invalid_argument on shape mismatch or a step both terminated and truncated
void compute_gae(const GaeInput& in, const std::array<double, harness::kTaskCount>& gamma,
                 double lambda, Eigen::MatrixXf& advantages, Eigen::MatrixXf& returns);

// normalise advantages to zero mean and unit std within each task separately, so that a
// task with large rewards does not drown the others' gradients; a task with one sample
// gets 0, eps guards a zero std
void normalize_advantages_per_task(Eigen::Ref<Eigen::VectorXf> advantages,
                                   const Eigen::Ref<const Eigen::VectorXi>& task,
                                   double eps = 1e-8);

// --- loss ---
struct PpoLossConfig {
  double clip = 0.2;              // ε of the surrogate: ratio kept in [1 − ε, 1 + ε]
  double value_clip = 0.2;        // value prediction kept within ±this of the old one; ≤ 0: off
  double value_coef = 2.0;        // L_v = value_coef · ½ · mean(max(unclipped², clipped²))
  double entropy_coef = 0.0;      // L_e = −entropy_coef · mean(entropy)
  double bounds_coef = 1e-4;      // L_b = bounds_coef · mean(Σ relu(|μ| − bound)²)
  double bound = 1.1;             // soft bound on the Gaussian mean (actions live in [-1, 1])
};

// one (part of a) minibatch; a minibatch split over threads passes the full minibatch
// size as `total` so that the parts' losses and gradients add up to the whole's
template <class S>
struct PpoSamples {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  Eigen::Ref<const Mat> action;     // A × B, sampled (unclipped) actions
  Eigen::Ref<const Vec> old_logp;   // B, log π_old(a|s)
  Eigen::Ref<const Mat> old_mean;   // A × B, μ_old, for the KL
  Eigen::Ref<const Vec> old_log_std;  // A, log σ_old, for the KL
  Eigen::Ref<const Vec> advantage;  // B, normalised
  Eigen::Ref<const Vec> ret;        // B, value target (in the critic's output space)
  Eigen::Ref<const Vec> old_value;  // B, critic's output at rollout time (same space)
};

// sums over the part, each already divided by `total`
struct PpoLossTerms {
  double policy = 0;     // −mean(min(ρA, clip(ρ)A))
  double value = 0;      // value_coef · ½ · mean(...)
  double entropy = 0;    // mean entropy of the Gaussian (not multiplied by the coef)
  double bounds = 0;     // bounds_coef · mean(...)
  double total = 0;      // policy + value − entropy_coef·entropy + bounds
  double kl = 0;         // mean KL(π_old ‖ π) (analytic, diagonal Gaussians)
  double clip_frac = 0;  // share of samples whose ratio is outside [1 − ε, 1 + ε]
};

// loss of the part and, when the pointers are non-null, its gradients (overwritten):
// d_mean A × B, d_log_std A (this part's share), d_value B
template <class S>
PpoLossTerms ppo_loss(const PpoSamples<S>& batch,
                      const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>>& mean,
                      const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, 1>>& log_std,
                      const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, 1>>& value,
                      const PpoLossConfig& cfg, int total,
                      Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>* d_mean,
                      Eigen::Matrix<S, Eigen::Dynamic, 1>* d_log_std,
                      Eigen::Matrix<S, Eigen::Dynamic, 1>* d_value);

// log N(a; μ, diag σ²) per column
template <class S>
void gaussian_log_prob(const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>>& action,
                       const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>>& mean,
                       const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, 1>>& log_std,
                       Eigen::Ref<Eigen::Matrix<S, Eigen::Dynamic, 1>> logp);

// --- learning rate ---
enum class LrSchedule {
  adaptive_kl,  // rl_games: ÷factor when KL > 2·target, ×factor when KL < target/2
  linear,       // initial → min linearly over the run
  constant,
};
struct LrConfig {
  LrSchedule schedule = LrSchedule::adaptive_kl;
  double initial = 3e-4;   // paper: not given; rl_games IsaacGym default 3e-4
  double min = 1e-6;       // lower bound (adaptive) / final value (linear)
  double max = 1e-2;       // upper bound (adaptive)
  double kl_target = 0.016;  // rl_games kl_threshold (0.008–0.016 in its IsaacGym configs)
  double factor = 1.5;     // rl_games' adaptive step
};
// next learning rate after a minibatch with the measured KL at progress ∈ [0, 1]
double next_learning_rate(const LrConfig& cfg, double lr, double kl, double progress);

// --- running statistics (Chan et al. parallel merge, double) ---
struct RunningMeanStd {
  double mean = 0, var = 1, count = 0;
  void update(double batch_mean, double batch_var, double batch_count);
  double stddev(double eps = 1e-8) const;
};

}  // namespace gear::policies
