// A batch of N independent quadrotors stepped together, one action each per policy step
// (control.substeps Bullet substeps of 1 ms). Envs are split into contiguous ranges over
// worker threads; each worker owns one Bullet world. Results do not depend on the thread
// count (bodies never interact).
//
// Decisions written down here:
// - Threads: worker 0 is the calling thread, so n_threads = 2 means one extra thread.
// - Each env's rate controller uses that env's own (possibly randomised) inertia and gains,
//   i.e. the firmware is matched to the airframe it flies.
// - Per substep the motor lag is advanced first and the force/torque of the resulting
//   thrusts is applied over the substep (zero-order hold at the lagged value).
// - Physics terminations are checked once per policy step, after the read-out; a
//   terminated env is taken out of its Bullet world (frozen) until the next reset().
// - Wind (physics/disturbance.h) enters the linear drag through the air-relative velocity,
//   -K (v - w); the gust is advanced once per substep from the env's own stream.
// - Action delay d substeps: at substep t of the episode the command in effect is the one
//   given at policy step floor((t - d) / substeps), the reset command before that.
//   Observation delay d: observed_state(i) is the state d substeps before the present one
//   (the reset state before that); state(i) stays the present one.
// - Envs start (after construction) at the default QuadState with hover thrust, nominal
//   params, status running.
#pragma once
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <vector>

#include "physics/disturbance.h"
#include "physics/exit_status.h"
#include "physics/quad_params.h"
#include "physics/quad_state.h"

namespace gear::physics {

class BatchSim {
 public:
  // n_threads <= 0: std::thread::hardware_concurrency()
  BatchSim(int n_envs, int n_threads, const QuadParams& nominal = gear_fpv());
  ~BatchSim();
  BatchSim(const BatchSim&) = delete;
  BatchSim& operator=(const BatchSim&) = delete;

  int size() const;
  int threads() const;

  // place env i at state s0 with parameters params (validated); clears controller memory
  void reset(int i, const QuadParams& params, const QuadState& s0);
  // the same with a wind and delays for this episode (validated: delays in
  // [0, kMaxDelaySubsteps])
  void reset(int i, const QuadParams& params, const QuadState& s0, const Disturbance& d);

  // one policy step for every env: actions(:, i) = [f_sum_n, omega_cmd_b] in physical
  // units (clipped to [0, f_max_total] and ±omega_cmd_max). Envs whose status is not
  // running are left untouched.
  void step(const Eigen::Ref<const Eigen::Matrix4Xd>& actions);

  const QuadState& state(int i) const;
  // what the policy observes: state(i) without observation delay, else the delayed state
  const QuadState& observed_state(int i) const;
  // the command in effect over the last substep: [f_sum_n, omega_cmd_b] after clipping
  Eigen::Vector4d applied_command(int i) const;
  const QuadParams& params(int i) const;
  // running, crash_low, nan or spin_out (physics terminations only)
  ExitStatus status(int i) const;

  // run fn(begin, end) over the env ranges of the worker threads, in parallel; used by
  // the harness to fuse its per-env work with the simulator's thread layout
  void parallel_for(const std::function<void(int begin, int end)>& fn);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gear::physics
