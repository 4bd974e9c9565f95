// Episode drawing and per-step bookkeeping of one drone (see harness/env_core.h).
#include "harness/env_core.h"

#include <algorithm>
#include <cmath>

#include "harness/observation.h"

namespace gear::harness {

namespace {

constexpr double kPi = 3.141592653589793;

}  // namespace

Eigen::Vector3d random_unit(Rng& rng) {
  for (;;) {
    Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
    const double n = v.norm();
    if (n > 1e-6) return v / n;
  }
}

void draw_start(Task task, const StartRanges& r, const TaskParams& tp, double scale,
                const physics::QuadParams& params, Rng& rng, TaskGeometry& geo,
                physics::QuadState& s) {
  // geometry: anchor in a box at the anchor altitude, any plane yaw
  geo.anchor_w = Eigen::Vector3d(rng.symmetric(r.anchor_xy_m), rng.symmetric(r.anchor_xy_m),
                                 r.altitude_m + rng.symmetric(r.altitude_jitter_m));
  geo.psi_w = rng.symmetric(kPi);

  double yaw = geo.psi_w;
  s = physics::QuadState{};
  switch (task) {
    case Task::hover: {
      // uniform in the ball: radius ∝ cbrt(u)
      const double rad = r.hover_offset_m * std::cbrt(rng.uniform());
      s.p_w = geo.anchor_w + rad * random_unit(rng);
      yaw = geo.psi_w + rng.symmetric(r.hover_yaw_rad);
      break;
    }
    case Task::rotate:
      s.p_w = geo.anchor_w -
              tp.rotate_radius_m * Eigen::Vector3d(std::cos(geo.psi_w), std::sin(geo.psi_w), 0);
      break;
    case Task::flip:
    case Task::roll: s.p_w = geo.anchor_w; break;
  }
  s.p_w.z() = std::max(s.p_w.z(), kMinStartAltitudeM);

  // perturbations: tilt about a random horizontal axis, velocity, rates, motor thrusts
  const double tilt = scale * r.tilt_rad * rng.uniform();
  const double axis = rng.symmetric(kPi);
  s.q_wb = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0));
  s.v_w = scale * r.speed_m_s * rng.uniform() * random_unit(rng);
  s.omega_b = scale * r.rate_rad_s * rng.uniform() * random_unit(rng);
  const double share = params.hover_thrust_n() / 4.0;
  for (int k = 0; k < 4; ++k) {
    const double f = share * (1.0 + scale * rng.symmetric(r.motor_frac));
    s.motor_thrust_n[k] = std::clamp(f, 0.0, params.dynamics.motor_f_max_n);
  }
}

Eigen::Vector4d start_action(const physics::QuadState& start, const physics::QuadParams& params) {
  return normalized_action(start.motor_thrust_n.sum(), Eigen::Vector3d::Zero(), params)
      .cwiseMax(-1.0)
      .cwiseMin(1.0);
}

void EnvCore::begin(const EpisodeSpec& spec, const Rng& rng, double policy_dt_s) {
  spec_ = spec;
  rng_ = rng;
  tracker_.begin(spec.cmd, spec.geometry, spec.task_params, spec.start);
  horizon_steps_ = tracker_.horizon_steps(policy_dt_s);
  prev_action_ = start_action(spec.start, spec.params);
  has_bias_ = !spec.obs_bias.isZero();
  ret_ = 0;
}

void EnvCore::observe(const physics::QuadState& s, const physics::QuadParams& nominal,
                      const ObservationNoise* noise, float* actor, float* critic) {
  const RelativeState rel = relative_state(s, tracker_.reference(s));
  float clean[obs::kActorDim];
  write_actor_obs(rel, prev_action_, spec_.cmd.task, tracker_.obs_scalar(), clean);
  if (critic) write_critic_obs(clean, s, spec_.params, nominal, critic);
  std::copy(clean, clean + obs::kActorDim, actor);
  if (has_bias_)  // what the policy sees is biased; the critic keeps the clean state
    for (int k = 0; k < 3; ++k) {
      actor[obs::kPRel + k] += static_cast<float>(spec_.obs_bias[k]);
      actor[obs::kVRel + k] += static_cast<float>(spec_.obs_bias[3 + k]);
      actor[obs::kOmegaRel + k] += static_cast<float>(spec_.obs_bias[6 + k]);
    }
  if (noise) add_observation_noise(*noise, rng_, actor);
}

StepOutcome EnvCore::after_step(const physics::QuadState& s, ExitStatus physics_status) {
  StepOutcome out;
  if (physics_status == ExitStatus::nan) {
    // nothing about a non-finite state is meaningful: no reward, no task update
    out.terminated = true;
    out.exit = ExitStatus::nan;
    return out;
  }
  tracker_.update(s);
  const RelativeState rel = relative_state(s, tracker_.reference(s));
  out.reward = tracker_.reward(s, rel).total();
  ret_ += out.reward;
  if (physics_status != ExitStatus::running) {
    out.terminated = true;
    out.exit = physics_status;
  } else if (tracker_.steps() >= horizon_steps_) {
    out.truncated = true;
    out.exit = tracker_.exit_status(ExitStatus::running, s);
  }
  return out;
}

}  // namespace gear::harness
