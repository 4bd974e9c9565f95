// The evaluation figures (PNG via OpenCV, offscreen):
//   trajectories_<policy>_<scenario>.png: x-y, x-z, y-z projections of the recorded
//     episodes with their reference paths;
//   timeseries_<policy>_<scenario>.png: position, attitude, body rates, motor thrusts and
//     the normalised action of the first recorded episode;
//   sr_vs_cmd_<scenario>.png: success rate (Wilson 95 % bars) versus the command scalar,
//     one curve per policy, the training range shaded (scenarios whose command varies);
//   sr_vs_<factor>_<scenario>.png: the same against each episode condition that varies
//     within the scenario (mass, inertia, motor_f_max, motor_tau, drag, wind,
//     action_delay, observation_delay, position_bias, velocity_bias, rate_bias:
//     harness::EpisodeConditions; airframe factors only beyond the usual ±10 %).
#pragma once
#include <string>
#include <vector>

#include "reports/eval_report.h"

namespace gear::reports {

// writes the figures into dir (which must exist); returns the file names written
std::vector<std::string> write_eval_plots(const EvalReport& report, const std::string& dir);

// a name safe in file names: [a-z0-9_-], other characters become '-'
std::string file_slug(const std::string& s);

}  // namespace gear::reports
