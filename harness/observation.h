// Observation layouts shared by the tasks, the networks and the trainer, and the
// functions that fill them and map the policy's action back to physical units.
// Actor (27): s_rel (18) + previous action (4) + cmd (5). R_rel is flattened column by
// column so that the x-y part of each column is an adjacent ρ₁ pair (SPEC §5).
// The cmd scalar is the task's obs_scalar(): roll shows the remaining turns n.
#pragma once
#include <Eigen/Core>

#include "harness/command.h"
#include "harness/task.h"
#include "harness/train_tasks.h"
#include "physics/quad_params.h"
#include "physics/quad_state.h"
#include "physics/rng.h"

namespace gear::harness::obs {

inline constexpr int kPRel = 0;      // p_rel = Rᵀ(p_des − p), 3
inline constexpr int kVRel = 3;      // v_rel = Rᵀ(v_des − v), 3
inline constexpr int kOmegaRel = 6;  // ω_rel = ω_des_b − ω_b, 3
inline constexpr int kRRel = 9;      // R_rel = Rᵀ R_z(ψ_des), 9, column-major
inline constexpr int kPrevAction = 18;  // previous normalised action [-1, 1]^4
inline constexpr int kCmd = 22;         // one-hot task (4) + scalar (1)
inline constexpr int kCmdScalar = 26;
inline constexpr int kActorDim = 27;

// Critic: the clean actor observation, then privileged terms
inline constexpr int kMotorThrust = 27;  // motor thrusts / motor f_max, 4
inline constexpr int kParams = 31;       // mass, Jxx, Jyy, Jzz, f_max, tau, drag_xy, drag_z
                                         // as ratios to nominal minus 1, 8
inline constexpr int kCriticDim = 39;

inline constexpr int kActionDim = 4;  // [f_sum, ω_x, ω_y, ω_z], normalised to [-1, 1]

}  // namespace gear::harness::obs

namespace gear::harness {

// clean actor observation (kActorDim floats at out)
void write_actor_obs(const RelativeState& rel, const Eigen::Vector4d& prev_action, Task task,
                     double cmd_scalar, float* out);
// adds zero-mean Gaussian noise to the s_rel part of an actor observation
void add_observation_noise(const ObservationNoise& noise, Rng& rng, float* actor_obs);
// critic observation (kCriticDim floats at out) from a clean actor observation
void write_critic_obs(const float* clean_actor_obs, const physics::QuadState& s,
                      const physics::QuadParams& params, const physics::QuadParams& nominal,
                      float* out);

// action mapping: a ∈ [-1, 1]^4 (clipped here) → [f_sum (N), ω_cmd_b (rad/s)], with
// f_sum = (a0 + 1)/2 · f_max_total and ω = a[1:4] · omega_cmd_max of params
Eigen::Vector4d physical_action(const Eigen::Vector4d& a, const physics::QuadParams& params);
// inverse mapping (no clipping): what normalised action commands f_sum and ω_cmd_b
Eigen::Vector4d normalized_action(double f_sum_n, const Eigen::Vector3d& omega_cmd_b,
                                  const physics::QuadParams& params);

}  // namespace gear::harness
