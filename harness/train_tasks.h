// What the trainer samples from: task weights, command ranges, start ranges, task
// constants, noise, domain randomisation. A training config names one of these (JSON in
// policies/). The curriculum level (VecEnv::set_curriculum) scales the domain
// randomisation and the start perturbations (tilt, speed, rate, motor thrusts); the task
// geometry (hover offset and yaw, anchors) is always drawn in full.
#pragma once
#include <array>

#include "harness/command.h"
#include "harness/task.h"
#include "physics/exit_status.h"
#include "physics/quad_params.h"
#include "physics/randomization.h"

namespace gear::harness {

struct CommandRange {
  double lo = 0, hi = 0;  // uniform in [lo, hi]
};

struct ObservationNoise {
  double p_m = 0.01, v_m_s = 0.02, omega_rad_s = 0.05, R = 0.01;  // stddev, actor only
};

struct TrainTasks {
  std::array<double, kTaskCount> weight{1, 1, 1, 1};  // sampling weight per task
  // paper training ranges: hover 0, flip ω ∈ [4, 6], roll N ∈ [-3, 3], rotate |v| ≤ 4.
  // Roll turns are integers: N is drawn uniformly from the non-zero integers in [lo, hi]
  // (0 only when the range holds no other integer).
  std::array<CommandRange, kTaskCount> cmd{CommandRange{0, 0}, CommandRange{4, 6},
                                           CommandRange{-3, 3}, CommandRange{-4, 4}};
  TaskParams task_params;  // horizons, thresholds, radii (harness/task.h)
  StartRanges start;       // initial-state ranges at curriculum level 1
  physics::QuadParams nominal = physics::gear_fpv();
  physics::DomainRandomization dr;
  ObservationNoise noise;
};

}  // namespace gear::harness
