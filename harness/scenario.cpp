// Drawing episodes from a scenario (harness/scenario.h); the JSON loader is in
// harness/scenario_json.cpp.
#include "harness/scenario.h"

#include <cmath>

namespace gear::harness {

double sample_command(const Scenario& sc, Rng& rng) {
  if (sc.distribution == CommandDistribution::set) {
    const int k = rng.integer(0, static_cast<int>(sc.cmd_values.size()) - 1);
    return sc.cmd_values[k];
  }
  return rng.uniform(sc.cmd.lo, sc.cmd.hi);
}

bool in_distribution(const Scenario& sc, double scalar) {
  return scalar >= sc.train.lo && scalar <= sc.train.hi;
}

EpisodeSpec draw_episode(const Scenario& sc, const physics::QuadParams& nominal, Rng& rng) {
  EpisodeSpec spec;
  spec.cmd.task = sc.task;
  spec.cmd.scalar = sample_command(sc, rng);
  spec.task_params = sc.task_params;
  spec.params = physics::randomize(physics::scaled(nominal, sc.scale), sc.dr,
                                   sc.randomization_level, rng);
  // evaluation starts use the scenario's ranges in full
  draw_start(sc.task, sc.start, sc.task_params, 1.0, spec.params, rng, spec.geometry,
             spec.start);
  // wind and latency draw only when present, after everything else: files without them
  // keep their episodes
  auto draw = [&rng](const CommandRange& r) { return r.lo == r.hi ? r.lo : rng.uniform(r.lo, r.hi); };
  if (sc.wind.enabled) {
    physics::WindSpec& w = spec.disturbance.wind;
    const double speed = draw(sc.wind.speed_m_s), dir = draw(sc.wind.direction_rad);
    w.mean_w = Eigen::Vector3d(speed * std::cos(dir), speed * std::sin(dir), draw(sc.wind.vertical_m_s));
    w.gusts = sc.wind.gusts;
    w.sigma_m_s = sc.wind.intensity_m_s;
    w.tau_s = sc.wind.time_scale_s;
    w.length_m = sc.wind.length_scale_m;
    if (w.gusts != physics::GustModel::none) w.seed = rng.next();
  }
  const double step_ms = 1000.0 * nominal.control.substep_s();
  auto delay = [&](const CommandRange& r) {
    const int lo = static_cast<int>(std::lround(r.lo / step_ms)), hi = static_cast<int>(std::lround(r.hi / step_ms));
    return lo == hi ? lo : rng.integer(lo, hi);
  };
  spec.disturbance.action_delay_substeps = delay(sc.latency.action_ms);
  spec.disturbance.observation_delay_substeps = delay(sc.latency.observation_ms);
  if (sc.sensor_bias.enabled()) {
    const double w[3] = {sc.sensor_bias.p_m, sc.sensor_bias.v_m_s, sc.sensor_bias.omega_rad_s};
    for (int k = 0; k < 9; ++k) spec.obs_bias[k] = rng.symmetric(w[k / 3]);
  }
  return spec;
}

}  // namespace gear::harness
