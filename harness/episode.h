// What one evaluation episode produced: the input of metrics/ and reports/.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "harness/command.h"
#include "physics/exit_status.h"

namespace gear::harness {

// one sample per policy step (recorded only for episodes asked for)
struct TrajectorySample {
  double t_s = 0;
  Eigen::Vector3d p_w, v_w, p_des_w;
  Eigen::Quaterniond q_wb;
  Eigen::Vector3d omega_b, omega_des_b;
  Eigen::Vector4d motor_thrust_n;
  Eigen::Vector4d action;  // normalised action applied at this step
};

// what the episode's drone and air were, for per-episode records (episodes.csv): airframe
// factors relative to the scenario's preset (scale × randomisation; inertia: mean of the
// three axes' factors, drag: the horizontal one), the wind and the delays
struct EpisodeConditions {
  double mass = 1, inertia = 1, motor_f_max = 1, motor_tau = 1, drag = 1;
  double wind_speed_m_s = 0;   // |mean wind| (3-D)
  double gust_sigma_m_s = 0;   // gust intensity (0: none)
  double action_delay_ms = 0, observation_delay_ms = 0;
  double bias_p_m = 0, bias_v_m_s = 0, bias_omega_rad_s = 0;  // |sensor bias| (3-D)
};

struct EpisodeResult {
  int index = 0;               // episode index within the scenario
  Command cmd;
  bool in_distribution = true;  // cmd inside the scenario's training range
  bool success = false;
  ExitStatus exit = ExitStatus::running;
  double error = 0;            // the task's primary error (harness/task.h names it); after a
                               // nan exit, that of the last finite state
  double ret = 0;              // undiscounted return
  int steps = 0;
  EpisodeConditions conditions;
  std::vector<TrajectorySample> trajectory;  // empty unless recorded
};

}  // namespace gear::harness
