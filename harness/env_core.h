// One drone's episode bookkeeping, shared by the training VecEnv and the evaluation
// runner so that both run the same pipeline (RLtools l2f order): draw the episode
// (command, geometry, parameters, start state) → observe → [physics step] → update the
// task → reward → termination. No allocation after construction.
#pragma once
#include <Eigen/Core>

#include "harness/command.h"
#include "harness/task.h"
#include "harness/train_tasks.h"
#include "physics/disturbance.h"
#include "physics/exit_status.h"
#include "physics/quad_params.h"
#include "physics/quad_state.h"
#include "physics/randomization.h"
#include "physics/rng.h"

namespace gear::harness {

// everything that defines one episode before it starts
struct EpisodeSpec {
  Command cmd;
  TaskParams task_params;
  TaskGeometry geometry;
  physics::QuadParams params;
  physics::QuadState start;
  physics::Disturbance disturbance;  // wind and delays (none unless the scenario asks)
  // constant per episode, added to the actor's p_rel, v_rel, ω_rel (body frame, SI);
  // zero unless the scenario has "sensor_bias"
  Eigen::Matrix<double, 9, 1> obs_bias = Eigen::Matrix<double, 9, 1>::Zero();
};

// a direction uniform on the unit sphere (normalised Gaussian draw; the start perturbations
// of training episodes and of maneuver sequences)
Eigen::Vector3d random_unit(Rng& rng);

// draws geometry and start state for a task (SPEC §3 default starts): hover from a random
// offset in a ball around the target with a random yaw to it; rotate on the circle facing
// the centre; flip and roll at the start point in level hover. The perturbations (tilt,
// speed, rate, motor thrusts) are scaled by perturbation_scale. Starts are clamped to
// z ≥ kMinStartAltitudeM. motor thrusts use params (the episode's randomised drone).
void draw_start(Task task, const StartRanges& ranges, const TaskParams& task_params,
                double perturbation_scale, const physics::QuadParams& params, Rng& rng,
                TaskGeometry& geometry, physics::QuadState& start);

// normalised action that produced the start's motor thrusts with zero rates: the
// "previous action" an episode begins with
Eigen::Vector4d start_action(const physics::QuadState& start, const physics::QuadParams& params);

struct StepOutcome {
  double reward = 0;
  bool terminated = false;  // physics end: crash_low, nan, spin_out
  bool truncated = false;   // horizon
  ExitStatus exit = ExitStatus::running;
};

class EnvCore {
 public:
  // start the episode; rng is kept for observation noise
  void begin(const EpisodeSpec& spec, const Rng& rng, double policy_dt_s);
  // actor (clean, then noisy if noise != nullptr) and critic observations of state s
  void observe(const physics::QuadState& s, const physics::QuadParams& nominal,
               const ObservationNoise* noise, float* actor, float* critic);
  // remember the normalised action applied this step (clipped to [-1, 1])
  void set_action(const Eigen::Vector4d& a) { prev_action_ = a.cwiseMax(-1.0).cwiseMin(1.0); }
  const Eigen::Vector4d& action() const { return prev_action_; }
  // after the physics step: update the task with the new state and decide the end
  StepOutcome after_step(const physics::QuadState& s, ExitStatus physics_status);

  const TaskTracker& tracker() const { return tracker_; }
  const EpisodeSpec& spec() const { return spec_; }
  Rng& rng() { return rng_; }
  double episode_return() const { return ret_; }
  int steps() const { return tracker_.steps(); }
  int horizon_steps() const { return horizon_steps_; }

 private:
  EpisodeSpec spec_;
  TaskTracker tracker_;
  Rng rng_;
  Eigen::Vector4d prev_action_ = Eigen::Vector4d::Zero();
  int horizon_steps_ = 1;
  bool has_bias_ = false;
  double ret_ = 0;
};

}  // namespace gear::harness
