// The vectorised training environment: N drones, tasks sampled per episode (by weight),
// commands from the training ranges, starts and domain randomisation scaled by the
// curriculum level, noisy actor / clean privileged critic observations, auto-reset.
// Batched reset/step run over the simulator's worker threads. Episode e of env i draws
// everything (task, command, parameters, start, noise) from a stream of (seed, i, e), so
// results depend only on the seed and the actions, never on the thread count.
// A step allocates nothing.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "harness/command.h"
#include "harness/train_tasks.h"
#include "physics/exit_status.h"
#include "physics/rng.h"

namespace gear::harness {

// statistics of an episode that ended during the last step()
struct FinishedEpisode {
  Task task = Task::hover;
  double cmd_scalar = 0;  // the episode's command (roll: N)
  double ret = 0;         // undiscounted return
  int steps = 0;
  bool success = false;
  ExitStatus exit = ExitStatus::running;
  double error = 0;  // the task's primary error (harness/task.h)
};

// a training command for task from range (roll: a non-zero integer, see TrainTasks)
double sample_train_command(Task task, const CommandRange& range, Rng& rng);

class VecEnv {
 public:
  // first_env: the global index of env 0 (MPI ranks each hold a block of one batch of
  // envs, comm/comm.h); env i draws from the stream of env first_env + i
  VecEnv(const TrainTasks& config, int n_envs, int n_threads, std::uint64_t seed,
         int first_env = 0);
  ~VecEnv();

  int size() const;
  int threads() const;
  const TrainTasks& config() const;
  // randomisation curriculum level in [0, 1] (applies to episodes started afterwards;
  // the constructor starts every env at level 1: set_curriculum, then reset_all)
  void set_curriculum(double level);
  double curriculum() const;
  void reset_all();

  // current observations, kActorDim × N (noisy) and kCriticDim × N (clean, privileged)
  const Eigen::MatrixXf& actor_obs() const;
  const Eigen::MatrixXf& critic_obs() const;
  // task of each env's current episode
  const std::vector<Task>& tasks() const;

  // apply normalised actions (kActionDim × N, clipped to [-1, 1]); ended envs reset
  // automatically, so actor_obs()/critic_obs() afterwards show the new episodes
  void step(const Eigen::Ref<const Eigen::MatrixXf>& actions);
  const Eigen::VectorXf& reward() const;
  // terminated: physics end (crash, nan, spin_out) -> no bootstrap; truncated: horizon
  // or task end -> bootstrap from final_critic_obs
  const std::vector<std::uint8_t>& terminated() const;
  const std::vector<std::uint8_t>& truncated() const;
  // critic observation of the final state of envs that ended in the last step
  // (columns of envs that did not end are unspecified)
  const Eigen::MatrixXf& final_critic_obs() const;
  // episodes finished in the last step()
  const std::vector<FinishedEpisode>& finished() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gear::harness
