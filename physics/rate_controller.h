// Body-rate controller of the 1000 Hz inner loop:
// tau_b = J (kp e + ki ∫e dt - kd dω/dt) + ω × (J ω),  e = ω_cmd - ω  (all body frame).
// The gyroscopic feed-forward ω × Jω cancels the rigid body's own coupling, so each axis
// sees a decoupled J ω̇ = torque plant (up to the motor lag and saturation).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()

#include "physics/quad_params.h"

namespace gear::physics {

class RateController {
 public:
  RateController() = default;
  RateController(const RateControl& gains, const Eigen::Vector3d& inertia_kgm2, double dt_s);

  // clears the integral and the derivative memory
  void reset();
  // torque command (N·m, body) for rate command and measured rate (rad/s, body); inline:
  // it runs once per body and substep
  Eigen::Vector3d update(const Eigen::Vector3d& omega_cmd_b, const Eigen::Vector3d& omega_b) {
    const Eigen::Vector3d e = omega_cmd_b - omega_b;
    // anti-windup: the integral is bounded per axis
    integral_ = (integral_ + e * dt_s_).cwiseMax(-integral_limit_).cwiseMin(integral_limit_);
    // derivative on the measurement (no kick on command steps); zero on the first call
    const Eigen::Vector3d omega_dot = (omega_b - omega_prev_) * (has_prev_ ? 1.0 / dt_s_ : 0.0);
    omega_prev_ = omega_b;
    has_prev_ = true;
    const Eigen::Vector3d alpha =
        kp_.cwiseProduct(e) + ki_.cwiseProduct(integral_) - kd_.cwiseProduct(omega_dot);
    const Eigen::Vector3d j_omega = inertia_.cwiseProduct(omega_b);
    return inertia_.cwiseProduct(alpha) + omega_b.cross(j_omega);
  }

 private:
  Eigen::Vector3d kp_ = Eigen::Vector3d::Zero(), ki_ = Eigen::Vector3d::Zero(),
                  kd_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d inertia_ = Eigen::Vector3d::Zero();
  double integral_limit_ = 0.0;
  double dt_s_ = 1e-3;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();    // ∫e dt (rad)
  Eigen::Vector3d omega_prev_ = Eigen::Vector3d::Zero();  // last measured rate
  bool has_prev_ = false;
};

}  // namespace gear::physics
