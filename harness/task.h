// The four primitives (SPEC §3): per-step reference, relative state (paper eq. 4),
// the five-factor reward, success, primary error, completion predicate, exit status.
//
// A TaskTracker follows one maneuver of one drone: begin() from any current state with a
// TaskGeometry (so the maneuver sequencer can chain primitives), then once per policy step
// update() with the state after the physics step. It keeps the running quantities the
// definitions need (cumulative pitch for flip, cumulative roll φ and remaining turns n for
// roll, mean errors for rotate and flip). Everything here is pure math: no physics engine.
//
// Decisions where the paper is vague (SPEC decides the rest):
// - Rotate: p_des is the circle point nearest to the drone, at the centre's altitude;
//   v_des_w = R_z(ψ_des)[0, v, 0] (horizontal tangent; equals v_des_b = [0, v, 0] for a
//   level drone facing the centre). Success uses the horizontal radius error |ρ − r|.
// - Flip: the loop is the circle of radius r_f in the vertical plane through the start
//   point with yaw ψ_des, centre r_f above the start point; p_des is the loop point nearest
//   to the drone, v_des_w = ω r_f along the loop tangent (nose-up direction), ω_des_b =
//   [0, −ω, 0] until the cumulative pitch reaches flip_loops · 2π (the completion
//   predicate); then the flip turns into a hover at its start point (like the roll's return
//   to upright hover): p_des = start point, v_des = 0, ω_des = 0, the cmd scalar shown to
//   the policy drops to 0 and the task factor becomes the hover's attitude kernel. A loop
//   that followed a loop for the whole horizon asked for two loops at 5 rad/s in 2.5 s
//   while success asks for half of one, and the policy had no observation telling it how
//   far it had turned. Cumulative pitch is the unwrapped angle of the thrust axis in the
//   loop plane, counted from begin().
// - Roll: φ is the unwrapped angle of the thrust axis in the plane normal to the roll
//   axis R_z(ψ_des) e_x (absolute: φ = 0 upright), n = N − φ/2π. The paper's roll shaping
//   uses R_bw[0,0] for ψ_des = 0; we use its yaw-invariant form R_rel[0,0] = x_b · e_ψ.
// - Ang.Err (flip) is the mean over the loop's steps (all steps if the loop never
//   completes); Vel.Err / radius error (rotate) are means over every step of the episode
//   (states after each policy step).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string_view>

#include "harness/command.h"
#include "physics/exit_status.h"
#include "physics/quad_state.h"

namespace gear::harness {

// per-task constants with the SPEC defaults
struct TaskParams {
  double horizon_s = 0;  // 0: the task default (hover 5, flip 2.5, roll 4, rotate 5)
  double hover_pos_tol_m = 0.1;                     // success: final ‖p − p*‖ below this
  double hover_att_tol_rad = 0.17453292519943295;  // success: final attitude error (10°)
  double hover_settle_speed_m_s = 0.3;             // completion: also |v| below this
  double hover_settle_rate_rad_s = 1.0;            // completion: also |ω| below this
  double rotate_radius_m = 1.2;                    // circle radius r
  double rotate_radius_tol_m = 0.1;                // success: mean |ρ − r| below this
  double flip_radius_m = 0.5;                      // loop radius r_f
  double flip_angle_rad = 3.141592653589793;       // success: cumulative pitch reaches this
  int flip_loops = 1;                              // completion predicate (sequencer)
  double roll_rate_rad_s = 15.0;                   // ω_roll, cruise roll rate
  double roll_brake_1_s = 3.0;                     // k, braking gain near the end
  double roll_tol_rad = 0.26;                      // success / completion: |φ − 2πN|
};

// where a maneuver happens in the world (the sequencer sets these; scenarios draw them)
struct TaskGeometry {
  Eigen::Vector3d anchor_w = Eigen::Vector3d(0, 0, 2);  // hover target / flip+roll start
                                                        // point / rotate circle centre
  double psi_w = 0;                                     // hover yaw / maneuver plane yaw
                                                        // (rotate: initial heading)
};

// initial-state ranges for scenario and training starts (SPEC §3 "default starts")
struct StartRanges {
  double hover_offset_m = 1.5;   // start offset from the hover target (ball radius)
  double hover_yaw_rad = 3.141592653589793;  // start yaw = target yaw + U[−this, this]
  double tilt_rad = 0.2;         // initial tilt magnitude, U[0, this], random axis
  double speed_m_s = 0.2;        // initial speed magnitude, U[0, this], random direction
  double rate_rad_s = 0.2;       // initial body-rate magnitude, U[0, this], random axis
  double motor_frac = 0.1;       // initial motor thrusts: hover share × (1 + U[−this, this])
  double anchor_xy_m = 2.0;      // anchor x, y ~ U[−this, this] (world)
  double altitude_m = 3.0;       // anchor altitude (world z)
  double altitude_jitter_m = 0.3;  // anchor z += U[−this, this]; starts clamp to z ≥ 1.5 m
};

inline constexpr double kMinStartAltitudeM = 1.5;  // SPEC §2: every start at z ≥ 1.5 m

// the per-step reference of paper eq. (4)
struct Reference {
  Eigen::Vector3d p_des_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_des_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_des_b = Eigen::Vector3d::Zero();
  double psi_des = 0;
};

// paper eq. (4), body frame
struct RelativeState {
  Eigen::Vector3d p_rel, v_rel, omega_rel;
  Eigen::Matrix3d R_rel;
};
RelativeState relative_state(const physics::QuadState& s, const Reference& ref);

// kernel H(x; k) = 1 / (1 + k x)
inline double kernel_h(double x, double k) { return 1.0 / (1.0 + k * x); }

// the five factors of r = r_pos · r_lin · r_ang · r_cmd · r_task
struct RewardTerms {
  double pos = 0, lin = 0, ang = 0, cmd = 0, task = 0;
  double total() const { return pos * lin * ang * cmd * task; }
};

double default_horizon_s(Task t);
// the task's primary error as reports name it ("Hover.Err (m)", ...)
std::string_view error_name(Task t);

class TaskTracker {
 public:
  // start a maneuver at state s (measured angles start from s's attitude)
  void begin(const Command& cmd, const TaskGeometry& geometry, const TaskParams& params,
             const physics::QuadState& s);
  // after each policy step: advance the running quantities with the new state
  void update(const physics::QuadState& s);

  Reference reference(const physics::QuadState& s) const;
  // reward of the state s (after update(s)); rel must be relative_state(s, reference(s))
  RewardTerms reward(const physics::QuadState& s, const RelativeState& rel) const;

  // the command scalar shown to the policy (roll: remaining turns n; else cmd.scalar)
  double obs_scalar() const;
  // sequencer predicate: hover settled, flip after k loops, roll when n = 0, rotate never
  bool complete(const physics::QuadState& s) const;
  // the paper's success criterion, evaluated at the end of an episode in state s
  bool success(const physics::QuadState& s) const;
  // primary error at the end of an episode in state s
  double error(const physics::QuadState& s) const;
  // primary error at the last state the tracker saw (the one of begin() before any
  // update()): what an episode that ended in a non-finite state reports, since that
  // state has no error of its own
  double last_error() const;
  // exit status of an episode that ended in state s: a physics status (crash_low, nan,
  // spin_out) passes through; a horizon end gives success or timeout
  ExitStatus exit_status(ExitStatus physics_status, const physics::QuadState& s) const;

  double horizon_s() const { return horizon_s_; }
  int horizon_steps(double policy_dt_s) const;

  const Command& command() const { return cmd_; }
  const TaskGeometry& geometry() const { return geo_; }
  const TaskParams& params() const { return params_; }
  int steps() const { return steps_; }
  double pitch_change_rad() const { return pitch_ - pitch0_; }  // flip, nose-up positive
  bool looping() const;  // flip: the loop is not yet complete (false for other tasks)
  double roll_rad() const { return roll_; }                      // roll φ
  double remaining_turns() const;                                // roll n
  double mean_radius_error_m() const;                            // rotate
  double mean_speed_error_m_s() const;                           // rotate
  double mean_rate_error_rad_s() const;                          // flip

  // in-plane angles of the thrust axis (exposed for the tests and the controller)
  static double pitch_angle(const Eigen::Matrix3d& R_wb, double psi);  // flip plane
  static double roll_angle(const Eigen::Matrix3d& R_wb, double psi);   // roll plane

 private:
  Command cmd_;
  TaskGeometry geo_;
  TaskParams params_;
  double horizon_s_ = 0;
  Eigen::Vector3d e_h_, e_l_;  // R_z(ψ) e_x, R_z(ψ) e_y
  Eigen::Vector3d loop_centre_w_;
  int steps_ = 0;
  double pitch0_ = 0, pitch_ = 0, pitch_wrapped_ = 0;
  double roll_ = 0, roll_wrapped_ = 0;
  double sum_radius_err_ = 0, sum_speed_err_ = 0, sum_rate_err_ = 0;
  int loop_steps_ = 0;  // flip: steps taken under the loop reference
  double start_rate_err_ = 0, start_speed_err_ = 0;  // the errors of the state begin() saw
  Eigen::Vector3d last_p_w_ = Eigen::Vector3d::Zero();  // position of the last state seen
};

}  // namespace gear::harness
