// Quadrotor parameters, grouped by concern (RLtools l2f style), SI units, frames named.
// Presets are named functions; nothing else in the code base writes these numbers.
#pragma once
#include <Eigen/Core>
#include <string>

namespace gear::physics {

// rigid body and propulsion
struct Dynamics {
  double mass_kg = 0.46;                                   // total mass
  Eigen::Vector3d inertia_kgm2{5e-4, 7e-4, 8e-4};          // principal inertia, body frame
  double diagonal_m = 0.149;                               // motor-to-motor diagonal (X layout)
  double motor_f_max_n = 4.625;                            // max thrust per motor
  double motor_tau_s = 0.017;                              // first-order thrust lag
  double yaw_moment_m = 0.05;                              // yaw torque per motor = ±this × thrust
  Eigen::Vector3d drag_n_s_per_m{0.45, 0.45, 0.2};         // K_drag, world frame, x-y isotropic
  double gravity_m_s2 = 9.81;                              // |g|, world -z
};

// inner body-rate loop (1000 Hz): tau = J (kp e + ki ∫e - kd dω/dt) + ω × Jω
struct RateControl {
  Eigen::Vector3d kp_1_s{70.0, 70.0, 40.0};                // proportional gain on rate error
  Eigen::Vector3d ki_1_s2{0.0, 0.0, 0.0};                  // integral gain
  Eigen::Vector3d kd{0.0, 0.0, 0.0};                       // derivative gain on measured rate
  double integral_limit_rad = 0.5;                         // anti-windup bound on ∫e
};

// action mapping and timing
struct Control {
  double omega_cmd_max_rad_s = 20.0;                       // |ω_cmd| bound per axis
  double policy_dt_s = 0.01;                               // 100 Hz policy
  int substeps = 10;                                       // 1000 Hz physics + rate loop
  double substep_s() const { return policy_dt_s / substeps; }  // the physics step
};

// termination tests done by the simulator itself (task horizon lives in harness/)
struct Termination {
  double min_altitude_m = 0.2;                             // crash_low below this z (world)
  double omega_sanity_rad_s = 60.0;                        // spin_out beyond this |ω_b|
};

struct QuadParams {
  std::string name = "gear_fpv";
  Dynamics dynamics;
  RateControl rate;
  Control control;
  Termination termination;

  double f_max_total_n() const { return 4.0 * dynamics.motor_f_max_n; }
  double hover_thrust_n() const { return dynamics.mass_kg * dynamics.gravity_m_s2; }
};

// paper §V-A: 0.46 kg FPV, thrust-to-weight 4.1
QuadParams gear_fpv();
// a Crazyflie-class 33 g drone: proves the struct is general
QuadParams crazyflie();
// preset by name ("gear_fpv", "crazyflie"); throws std::invalid_argument naming the choices
QuadParams preset(const std::string& name);

// throws std::invalid_argument with a message naming the field and value
void validate(const QuadParams& params);

}  // namespace gear::physics
