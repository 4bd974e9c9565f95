// Fills actor and critic observations and maps actions (layouts in harness/observation.h).
#include "harness/observation.h"

#include <algorithm>

namespace gear::harness {

void write_actor_obs(const RelativeState& rel, const Eigen::Vector4d& prev_action, Task task,
                     double cmd_scalar, float* out) {
  for (int k = 0; k < 3; ++k) {
    out[obs::kPRel + k] = static_cast<float>(rel.p_rel[k]);
    out[obs::kVRel + k] = static_cast<float>(rel.v_rel[k]);
    out[obs::kOmegaRel + k] = static_cast<float>(rel.omega_rel[k]);
  }
  // column-major: out[kRRel + 3c + r] = R_rel(r, c)
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) out[obs::kRRel + 3 * c + r] = static_cast<float>(rel.R_rel(r, c));
  for (int k = 0; k < 4; ++k) out[obs::kPrevAction + k] = static_cast<float>(prev_action[k]);
  for (int k = 0; k < kTaskCount; ++k) out[obs::kCmd + k] = 0.0f;
  out[obs::kCmd + static_cast<int>(task)] = 1.0f;
  out[obs::kCmdScalar] = static_cast<float>(cmd_scalar);
}

void add_observation_noise(const ObservationNoise& noise, Rng& rng, float* o) {
  for (int k = 0; k < 3; ++k) {
    o[obs::kPRel + k] += static_cast<float>(noise.p_m * rng.normal());
    o[obs::kVRel + k] += static_cast<float>(noise.v_m_s * rng.normal());
    o[obs::kOmegaRel + k] += static_cast<float>(noise.omega_rad_s * rng.normal());
  }
  for (int k = 0; k < 9; ++k) o[obs::kRRel + k] += static_cast<float>(noise.R * rng.normal());
}

void write_critic_obs(const float* clean, const physics::QuadState& s,
                      const physics::QuadParams& params, const physics::QuadParams& nominal,
                      float* out) {
  std::copy(clean, clean + obs::kActorDim, out);
  const double fm = params.dynamics.motor_f_max_n;
  for (int k = 0; k < 4; ++k)
    out[obs::kMotorThrust + k] = static_cast<float>(s.motor_thrust_n[k] / fm);
  const auto& d = params.dynamics;
  const auto& n = nominal.dynamics;
  const double ratios[8] = {d.mass_kg / n.mass_kg,
                            d.inertia_kgm2.x() / n.inertia_kgm2.x(),
                            d.inertia_kgm2.y() / n.inertia_kgm2.y(),
                            d.inertia_kgm2.z() / n.inertia_kgm2.z(),
                            d.motor_f_max_n / n.motor_f_max_n,
                            d.motor_tau_s / n.motor_tau_s,
                            d.drag_n_s_per_m.x() / n.drag_n_s_per_m.x(),
                            d.drag_n_s_per_m.z() / n.drag_n_s_per_m.z()};
  for (int k = 0; k < 8; ++k) out[obs::kParams + k] = static_cast<float>(ratios[k] - 1.0);
}

Eigen::Vector4d physical_action(const Eigen::Vector4d& a, const physics::QuadParams& params) {
  const Eigen::Vector4d c = a.cwiseMax(-1.0).cwiseMin(1.0);
  const double w = params.control.omega_cmd_max_rad_s;
  return {0.5 * (c[0] + 1.0) * params.f_max_total_n(), c[1] * w, c[2] * w, c[3] * w};
}

Eigen::Vector4d normalized_action(double f_sum_n, const Eigen::Vector3d& omega_cmd_b,
                                  const physics::QuadParams& params) {
  const double w = params.control.omega_cmd_max_rad_s;
  return {2.0 * f_sum_n / params.f_max_total_n() - 1.0, omega_cmd_b.x() / w,
          omega_cmd_b.y() / w, omega_cmd_b.z() / w};
}

}  // namespace gear::harness
