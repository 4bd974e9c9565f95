// An evaluation scenario (SPEC §8): one task, its command distribution with the training
// range marked (ID/OOD split), start ranges, horizon, thresholds, randomisation, noise.
// Loaded strictly from JSON (harness/scenario_json.cpp): unknown or missing keys, wrong
// types and out-of-range values throw ScenarioError naming file, key, value and range.
// File layout (every key required except "description"):
//   { "name": str, "description": str (optional), "task": "hover|flip|roll|rotate",
//     "episodes": int, "seed": int,
//     "command": {"distribution": "uniform", "range": [lo, hi]}
//              | {"distribution": "set", "values": [x, ...]}   (roll: integers, set only),
//     "train_range": [lo, hi],
//     "task_params": {every TaskParams field}, "start": {every StartRanges field},
//     "physics": {"preset": str, "randomization_level": x (0..3),
//                 "randomization": {every DomainRandomization field},
//                 "scale": {mass, inertia, motor_f_max, motor_tau, drag} (optional, each
//                          optional, default 1)},
//     "observation_noise": {"enabled": bool, every ObservationNoise field},
//     "wind": {"speed_m_s": R, "direction_rad": R, "vertical_m_s": R (each optional),
//              "gusts": {"model": "none"} | {"model": "ou", "intensity_m_s": x,
//                        "time_scale_s": x} | {"model": "dryden", "intensity_m_s": x,
//                        "length_scale_m": x} (optional)}  (optional),
//     "latency": {"action_ms": R, "observation_ms": R (each optional)} (optional),
//     "sensor_bias": {"p_m": x, "v_m_s": x, "omega_rad_s": x (each optional)} (optional:
//                    a constant per episode, uniform in ±x per axis, on the actor's
//                    relative position, velocity and body rates) }
//   where R is a number or [lo, hi] (drawn uniformly per episode; latencies on the
//   physics step's grid). Files without the optional keys give the same episodes as
//   before the keys existed: the extra draws happen only when a key asks for them.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "harness/command.h"
#include "harness/env_core.h"
#include "harness/task.h"
#include "harness/train_tasks.h"
#include "physics/randomization.h"

namespace gear::harness {

struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class CommandDistribution { uniform, set };

struct Scenario {
  std::string path;    // file it was read from
  std::string sha256;  // of the file's bytes
  std::string name;
  Task task = Task::hover;
  int episodes = 4096;
  std::uint64_t seed = 0;
  CommandDistribution distribution = CommandDistribution::uniform;
  CommandRange cmd{0, 0};          // uniform: [lo, hi]
  std::vector<double> cmd_values;  // set: drawn uniformly from these
  CommandRange train{0, 0};        // scalar inside [lo, hi] -> in-distribution
  TaskParams task_params;          // horizon, thresholds, radii (harness/task.h)
  StartRanges start;               // initial-state ranges (harness/task.h)
  std::string preset = "gear_fpv";
  double randomization_level = 1.0;  // scales dr
  physics::DomainRandomization dr;
  bool observation_noise = false;  // evaluation default: clean actor observations
  ObservationNoise noise;
  physics::AirframeScale scale;      // applied to the preset before randomisation
  struct Wind {
    CommandRange speed_m_s{0, 0};         // mean horizontal speed
    CommandRange direction_rad{-3.141592653589793, 3.141592653589793};  // it blows towards
    CommandRange vertical_m_s{0, 0};      // mean vertical component
    physics::GustModel gusts = physics::GustModel::none;
    double intensity_m_s = 0, time_scale_s = 1, length_scale_m = 1;
    bool enabled = false;  // the key is present
  } wind;
  struct Latency {
    CommandRange action_ms{0, 0}, observation_ms{0, 0};
  } latency;
  // per-axis half-widths of a constant bias on what the policy sees (0: none)
  struct SensorBias {
    double p_m = 0, v_m_s = 0, omega_rad_s = 0;
    bool enabled() const { return p_m > 0 || v_m_s > 0 || omega_rad_s > 0; }
  } sensor_bias;
};

Scenario load_scenario(const std::string& path);
// parses a scenario from text; path names it in messages (sha256 of the text)
Scenario parse_scenario(const std::string& text, const std::string& path);

// the command scalar of an episode, drawn from the scenario's distribution
double sample_command(const Scenario& scenario, Rng& rng);
// scalar inside the training range
bool in_distribution(const Scenario& scenario, double scalar);
// episode i's command, geometry, parameters and start, all drawn from rng (the runner
// passes Rng::stream(seed, i)); nominal is physics::preset(scenario.preset)
EpisodeSpec draw_episode(const Scenario& scenario, const physics::QuadParams& nominal, Rng& rng);

}  // namespace gear::harness
