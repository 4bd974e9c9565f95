// Observation and action documentation of exported actors (see export_meta.h); the
// layout itself is owned by harness/observation.h, which the tests check this against.
#include "deploy/export_meta.h"

namespace gear::deploy {

const char* observation_doc() {
  return "obs[0..2]   p_rel = R^T (p_des - p), position error in the body frame (m)\n"
         "obs[3..5]   v_rel = R^T (v_des - v), velocity error in the body frame (m/s)\n"
         "obs[6..8]   w_rel = w_des - w, body-rate error in the body frame (rad/s)\n"
         "obs[9..17]  R_rel = R^T Rz(psi_des), column-major (obs[9 + 3c + r] = R_rel(r, c))\n"
         "obs[18..21] previous normalised action, as returned by gear_policy_mean and\n"
         "            clipped to [-1, 1]\n"
         "obs[22..25] task one-hot: hover, flip, roll, rotate\n"
         "obs[26]     command scalar: hover 0; flip loop rate (rad/s) while looping, else 0;\n"
         "            roll remaining turns (signed); rotate tangential speed (m/s, signed)\n"
         "Frames: world z up (gravity -z); body x forward, y left, z thrust axis; R = R_wb.";
}

const char* action_doc() {
  return "normalised action a in [-1, 1]^4: a0 collective thrust, a1..a3 body-rate command\n"
         "physical (CTBR): f_sum = (a0 + 1) / 2 * F_MAX_TOTAL_N (N), w_cmd_b = a1..3 *\n"
         "OMEGA_MAX_RAD_S (rad/s), tracked by the flight controller's body-rate loop";
}

}  // namespace gear::deploy
