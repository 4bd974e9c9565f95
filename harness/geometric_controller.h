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
// It is stateless (the Policy interface is const): it ignores the previous action.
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
  // one observation column (kActorDim) → one normalised action (kActionDim)
  Eigen::Vector4d act_one(const float* obs) const;

 private:
  physics::QuadParams nominal_;
  TaskParams task_;
  GeometricGains k_;
};

// the controller for a scenario's drone preset and task constants (`--policy geometric`)
std::unique_ptr<Policy> make_geometric_policy(const Scenario& scenario);

}  // namespace gear::harness
