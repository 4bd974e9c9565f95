// The reference controller `geometric`: a classical controller that flies through the
// same harness::Policy interface as the networks, from the actor observation alone.
// It proves the tasks are feasible with this drone and is the "classical control" row of
// every report.
//
// Everything is computed in the body frame from the relative state: world up in body is
// R_rel e3 (= Rᵀ e3), the maneuver heading is R_rel e1, the plane normal R_rel e2.
// - hover / rotate: cascaded position+velocity → desired acceleration (+ centripetal and
//   drag feed-forward for rotate, radial before tangential when thrust runs out) →
//   desired thrust axis and heading → body-rate command (tilt by axis-angle, yaw by the
//   heading error) and collective thrust = desired force along the current thrust axis.
// - flip: scripted loop: pitch rate −ω, roll/yaw rates keep body y on the plane normal,
//   thrust m g π while the thrust axis points up and none while it points down: from
//   hover, a constant-rate turn then has a periodic altitude (the up half reverses the
//   vertical speed the ballistic half builds, whatever the rate), plus an altitude
//   correction. It does not follow the 0.5 m loop: without entry speed it cannot.
// - roll: scripted: roll at the reference rate sign(n) min(ω_roll, k 2π|n|) with pitch/yaw
//   rates keeping body x on the roll axis and thrust holding altitude while the thrust
//   axis points up; within a quarter turn of the end it hands over to the hover law
//   (upright, heading ψ_des, holding the start point).
// Integral action (through Policy::act_with_memory, i.e. in the evaluation runner): the
// hover law adds ki ∫ p_rel dt, integrated in the reference frame (R_relᵀ p_rel) only while
// within integral_zone_m of the target and slower than integral_speed_m_s relative to it
// (a steady offset, not the approach), each axis clamped to a_int_max (anti-windup), zero
// at every episode start. It takes out steady offsets the PD law leaves: a heavier or
// weaker drone than the nominal one it computes thrust for, a steady wind. act() alone is
// the memoryless law (the training teacher uses it). It ignores the previous action.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>

#include "harness/policy.h"
#include "harness/scenario.h"
#include "harness/task.h"
#include "physics/quad_params.h"

namespace gear::harness {

struct GeometricGains {
  double kp_xy_1_s2 = 6.0;       // horizontal position gain
  double kd_xy_1_s = 4.5;        // horizontal velocity gain
  double kp_z_1_s2 = 25.0;       // vertical position gain (high: thrust acts directly)
  double kd_z_1_s = 10.0;        // vertical velocity gain
  double a_xy_max_m_s2 = 15.0;   // horizontal acceleration bound (hover)
  double track_thrust_min_frac = 0.1;  // hover/rotate: collective ≥ this · f_max, so that
                                      // the mixer keeps differential authority to stop a
                                      // spin (at zero collective no motor can slow down)
  double hover_tilt_max_rad = 0.9;  // hover: |a_xy| ≤ tan(this)·(a_z + g), so that a drone
                                    // above its target (a_z clamped near −g) still keeps
                                    // thrust instead of tilting towards horizontal at zero
                                    // thrust and falling (seen after a flip's loop)
  double kp_rot_1_s2 = 16.0;     // rotate radial position gain (stiff: thrust-scale errors
  double kd_rot_1_s = 8.0;       //   of a randomised drone load the radial loop by v²/r)
  double k_tilt_1_s = 15.0;      // tilt error → roll/pitch rate
  double k_yaw_1_s = 4.0;        // heading error → yaw rate
  double yaw_rate_max_rad_s = 6.0;
  double thrust_margin = 0.95;   // share of f_max the acceleration budget assumes
  double flip_kp_1_s2 = 3.0;     // flip altitude gain (while the thrust axis points up)
  double flip_kd_1_s = 0.0;      // flip vertical velocity gain
  double flip_boost = 1.2;       // flip: × m g π, covers drag and a heavier/weaker drone
  double k_align_1_s = 8.0;      // flip/roll: keeps the rotation axis on the plane axis
  double roll_handover_rad = 1.5707963267948966;  // roll: hover law within this of the end
  double roll_min_cos = 0.0;     // roll: hold altitude only while cos φ above this
  double roll_idle_frac = 0.05;  // roll: thrust share of f_max while inverted
  double ki_xy_1_s3 = 6.0;       // integral gains (stable: ki < kp kd on each axis)
  double ki_z_1_s3 = 40.0;
  double a_int_xy_max_m_s2 = 10.0;  // anti-windup: |ki ∫| per axis
  double a_int_z_max_m_s2 = 4.9;
  double integral_zone_m = 2.0;     // integrate only this close to the target
  double integral_speed_m_s = 1.0;  //   and this slow relative to it (settling, not approach)
};

class GeometricController final : public Policy {
 public:
  // nominal: the drone the controller is designed for (mass, f_max, rate bound);
  // task: the task constants (radii, roll rate and braking) the reference uses
  GeometricController(const physics::QuadParams& nominal, const TaskParams& task,
                      const GeometricGains& gains = {});
  std::string name() const override { return "geometric"; }
  void act(const Eigen::Ref<const Eigen::MatrixXf>& obs,
           Eigen::Ref<Eigen::MatrixXf> action) const override;
  // memory: the position-error integral (3 per env, reference frame)
  int memory_dim() const override { return 3; }
  void act_with_memory(const Eigen::Ref<const Eigen::MatrixXf>& obs,
                       Eigen::Ref<Eigen::MatrixXf> memory,
                       Eigen::Ref<Eigen::MatrixXf> action) const override;
  // one observation column (kActorDim) → one normalised action (kActionDim); with
  // integral (3 floats, updated) the hover law has integral action
  Eigen::Vector4d act_one(const float* obs, float* integral = nullptr) const;

 private:
  // memory: 3 x B, or 0 x 0 for the memoryless law
  void act_columns(const Eigen::Ref<const Eigen::MatrixXf>& obs,
                   Eigen::Ref<Eigen::MatrixXf> memory, Eigen::Ref<Eigen::MatrixXf> action) const;

  physics::QuadParams nominal_;
  TaskParams task_;
  GeometricGains k_;
};

// the controller for a scenario's drone preset and task constants (`--policy geometric`)
std::unique_ptr<Policy> make_geometric_policy(const Scenario& scenario);

}  // namespace gear::harness
