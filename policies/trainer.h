// The PPO trainer (SPEC §7): vectorised rollouts over worker threads, GAE, per-task
// advantage normalisation, per-task value normalisation (one per critic head), clipped
// PPO epochs with each minibatch split over the threads (one Agent::Workspace each),
// KL-adaptive learning rate, curriculum, observation normaliser, training log,
// checkpoint and exact resume; optionally a ramped crash penalty and teacher guidance
// towards the geometric controller (TrainConfig::guide, docs/training.md).
//
// Determinism and resume: every random stream is derived from (seed, counter) — the
// env seed and the action-noise streams from (seed, segment), the minibatch shuffle from
// (seed, iteration, epoch) — so the trainer's state is its counters, lr, value statistics
// and the agent. A *segment* is checkpoint_every iterations; at each segment start the
// envs are rebuilt from (seed, segment) and every episode restarts. Checkpoints are
// written only at segment starts, so a resumed run rebuilds exactly the envs the
// uninterrupted run built, and gives identical rows (all but the timing columns).
#pragma once
#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "harness/command.h"
#include "harness/geometric_controller.h"
#include "harness/vec_env.h"
#include "policies/agent.h"
#include "policies/ppo_math.h"
#include "policies/train_config.h"
#include "policies/trainer_pool.h"

namespace gear::policies {

// one train_log.csv row: the iterations since the previous row
struct TrainLogRow {
  std::int64_t iteration = 0;  // iterations done
  std::int64_t steps = 0;      // env steps done
  double wall_s = 0;           // training wall time so far (summed over resumed parts)
  double sps = 0;              // env steps per second over this row, rollout + update
  double rollout_s = 0;        // rollout time of this row
  double update_s = 0;         // update time of this row
  double cpu_s = 0;            // process CPU time of this row, all threads (on a shared
                               // machine steps / cpu_s × threads estimates the unshared sps)
  double lr = 0;               // learning rate at the row's end
  double curriculum = 0;       // curriculum level of the row's last iteration
  double policy_loss = 0, value_loss = 0, entropy = 0, kl = 0, clip_frac = 0;  // means
  double grad_norm = 0;        // mean pre-clip gradient norm
  double action_std = 0;       // mean σ of the Gaussian
  double guide_loss = 0;       // mean teacher-guidance loss (0 when off, TrainConfig::guide)
  // per task, over episodes that ended in this row (NaN where none did)
  std::array<double, harness::kTaskCount> ret{}, success{}, length{}, error{};
  std::array<std::int64_t, harness::kTaskCount> episodes{};
};

// CSV layout of the log; deterministic_columns() are those resume must reproduce
std::string train_log_header();
std::string format_train_log_row(const TrainLogRow& r);
std::vector<std::string> train_log_columns();
bool is_timing_column(const std::string& name);

class Trainer {
 public:
  // a fresh run; agent built by the caller (make_agent)
  Trainer(const TrainConfig& config, std::unique_ptr<Agent> agent);
  // continue from a checkpoint directory written by save_checkpoint (config must be
  // the run's resolved config); throws std::runtime_error naming the file at fault
  static std::unique_ptr<Trainer> resume(const TrainConfig& config, const std::string& dir);
  // puts back the previous checkpoint when a crash came between save_checkpoint's two
  // renames (only dir.old is left); does nothing otherwise
  static void recover_checkpoint(const std::string& dir);
  ~Trainer();

  // one rollout + update; returns true when it completed a log row (last_row())
  bool iterate();
  bool done() const { return steps_ >= config_.total_steps; }
  // true before an iteration that starts a segment (where checkpoints are taken)
  bool at_segment_start() const { return iteration_ % config_.checkpoint_every == 0; }

  std::int64_t iteration() const { return iteration_; }
  std::int64_t steps() const { return steps_; }
  std::int64_t total_iterations() const;
  double learning_rate() const { return lr_; }
  const TrainConfig& config() const { return config_; }
  const std::vector<TrainLogRow>& log() const { return log_; }
  const TrainLogRow& last_row() const { return log_.back(); }
  const Agent& agent() const { return *agent_; }

  // dir/agent (weights, normaliser, Adam) + dir/trainer.json; atomic (tmp + rename)
  void save_checkpoint(const std::string& dir) const;

 private:
  struct ThreadBuffers;
  struct Accum;

  void start_segment();
  void rollout();
  void record_step(int t, int e0, int e1, ThreadBuffers& tb);
  void observe_and_act(int t, int e0, int e1, ThreadBuffers& tb);
  void compute_targets();
  void update();
  void finish_iteration(double rollout_s, double update_s);
  double denormalize(double v, int task) const;  // critic output -> return units
  void gather_rollout();                         // every rank's env block to every rank

  // data-parallel ranks (comm::split_training): this rank simulates envs [e_lo_, e_hi_)
  // and computes the gradient of its share of every minibatch; after each rollout every
  // rank holds the whole batch, so targets, statistics and the shuffle are computed alike
  int rank_ = 0, ranks_ = 1, e_lo_ = 0, e_hi_ = 0;

  TrainConfig config_;
  std::unique_ptr<Agent> agent_;
  WorkerPool pool_;
  std::unique_ptr<harness::VecEnv> env_;

  // state saved in checkpoints
  std::int64_t iteration_ = 0, steps_ = 0;
  double lr_ = 0;
  double wall_s_ = 0;       // at the last finished iteration
  double wall_base_s_ = 0;  // wall time of the parts before a resume
  std::chrono::steady_clock::time_point clock_start_;
  std::array<RunningMeanStd, harness::kTaskCount> value_stats_;
  std::vector<TrainLogRow> log_;
  std::unique_ptr<Accum> accum_;  // the row in progress

  // rollout buffer; sample index t·N + e (columns of the obs matrices)
  int n_ = 0, t_len_ = 0;
  Eigen::MatrixXf obs_actor_, obs_critic_, action_, mean_;  // features × (T·N)
  std::unique_ptr<harness::GeometricController> teacher_;  // guidance (config_.guide)
  Eigen::MatrixXf teacher_action_;                          // 4 × (T·N) when guided
  Eigen::VectorXf logp_, value_net_;                       // T·N
  Eigen::MatrixXf reward_, value_, final_value_, adv_, ret_;  // N × T
  MatrixXu8 terminated_, truncated_;
  Eigen::MatrixXi task_;
  Eigen::VectorXf last_value_;
  Eigen::VectorXf old_log_std_;
  Eigen::VectorXf min_log_std_;  // per action, log of ppo.min_action_std (−∞: no floor)
  std::vector<Rng> noise_rng_;  // per env
  std::vector<int> perm_;
  std::vector<std::unique_ptr<ThreadBuffers>> tb_;
  double curriculum_ = 0;
};

}  // namespace gear::policies
