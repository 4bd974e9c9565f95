// What every exported actor carries beside its weights: where it came from (variant,
// source policy file and its SHA-256, gear's git revision) and the output scaling from
// normalised actions to collective thrust and body rates of the airframe it was trained on.
#pragma once
#include <string>

namespace gear::deploy {

struct ExportMeta {
  std::string variant;          // ablation variant of the source agent
  std::string policy_file;      // path of the source agent file, as given
  std::string policy_sha256;    // of that file
  std::string git_revision;     // of the gear build that exported it
  std::string airframe;         // preset whose limits scale the action
  double f_max_total_n = 0;     // collective thrust at a0 = +1 (N); a0 = −1 is 0 N
  double omega_max_rad_s = 0;   // body rate at |a_i| = 1, i = 1..3 (rad/s)
  int rate_hz = 100;            // policy call rate the actor was trained at
};

// the observation and action layouts, frames and units, one line per range (for the
// header comment and the ONNX doc string)
const char* observation_doc();
const char* action_doc();

}  // namespace gear::deploy
