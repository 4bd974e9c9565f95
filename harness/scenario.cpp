// Drawing episodes from a scenario (harness/scenario.h); the JSON loader is in
// harness/scenario_json.cpp.
#include "harness/scenario.h"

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
  spec.params = physics::randomize(nominal, sc.dr, sc.randomization_level, rng);
  // evaluation starts use the scenario's ranges in full
  draw_start(sc.task, sc.start, sc.task_params, 1.0, spec.params, rng, spec.geometry,
             spec.start);
  return spec;
}

}  // namespace gear::harness
