// Presets and validation of QuadParams. The only place where airframe numbers are written.
#include "physics/quad_params.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace gear::physics {

QuadParams gear_fpv() {
  // paper §V-A: 0.46 kg, diagonal 0.149 m, thrust-to-weight 4.1 (18.50 N total)
  QuadParams p;
  p.name = "gear_fpv";
  p.dynamics.mass_kg = 0.46;
  p.dynamics.inertia_kgm2 = {5e-4, 7e-4, 8e-4};
  p.dynamics.diagonal_m = 0.149;
  p.dynamics.motor_f_max_n = 4.625;
  p.dynamics.motor_tau_s = 0.017;
  p.dynamics.yaw_moment_m = 0.05;
  p.dynamics.drag_n_s_per_m = {0.45, 0.45, 0.2};
  p.dynamics.gravity_m_s2 = 9.81;
  // rate loop: P on the rate error plus gyroscopic feed-forward. With the 17 ms lag the loop
  // is 2nd order, zeta = 1 / (2 sqrt(kp tau)): kp 70 -> 0.46 (roll/pitch), 40 -> 0.61 (yaw).
  // Measured 10 rad/s steps at hover: roll 90 % in 36 ms, 18 % overshoot; pitch 44 ms, 15 %;
  // yaw 54 ms, 9 % (tests/physics/rate_controller_test.cpp holds the bounds)
  p.rate.kp_1_s = {70.0, 70.0, 40.0};
  p.rate.ki_1_s2 = {0.0, 0.0, 0.0};
  p.rate.kd = {0.0, 0.0, 0.0};
  p.rate.integral_limit_rad = 0.5;
  return p;
}

QuadParams crazyflie() {
  // Crazyflie 2.x class: 33 g with battery, 46 mm arms (92 mm diagonal), ~0.15 N per motor
  // (thrust-to-weight ~1.85), yaw moment coefficient ~6 mm, slower brushed-motor lag
  QuadParams p;
  p.name = "crazyflie";
  p.dynamics.mass_kg = 0.033;
  p.dynamics.inertia_kgm2 = {1.66e-5, 1.66e-5, 2.93e-5};
  p.dynamics.diagonal_m = 0.092;
  p.dynamics.motor_f_max_n = 0.15;
  p.dynamics.motor_tau_s = 0.02;
  p.dynamics.yaw_moment_m = 0.006;
  p.dynamics.drag_n_s_per_m = {0.01, 0.01, 0.015};
  p.dynamics.gravity_m_s2 = 9.81;
  p.rate.kp_1_s = {60.0, 60.0, 35.0};
  p.rate.ki_1_s2 = {0.0, 0.0, 0.0};
  p.rate.kd = {0.0, 0.0, 0.0};
  p.rate.integral_limit_rad = 0.5;
  p.control.omega_cmd_max_rad_s = 20.0;
  return p;
}

QuadParams preset(const std::string& name) {
  if (name == "gear_fpv") return gear_fpv();
  if (name == "crazyflie") return crazyflie();
  throw std::invalid_argument("unknown quadrotor preset '" + name +
                              "' (choices: gear_fpv, crazyflie)");
}

namespace {

[[noreturn]] void fail(const QuadParams& p, const std::string& field, double value,
                       const std::string& expected) {
  std::ostringstream os;
  os << "quadrotor parameters '" << p.name << "': " << field << " = " << value << " (expected "
     << expected << ")";
  throw std::invalid_argument(os.str());
}

void positive(const QuadParams& p, const std::string& field, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) fail(p, field, v, "finite and > 0");
}
void non_negative(const QuadParams& p, const std::string& field, double v) {
  if (!std::isfinite(v) || !(v >= 0.0)) fail(p, field, v, "finite and >= 0");
}
void finite(const QuadParams& p, const std::string& field, double v) {
  if (!std::isfinite(v)) fail(p, field, v, "finite");
}

const char* kAxis[3] = {"[0]", "[1]", "[2]"};

}  // namespace

void validate(const QuadParams& p) {
  const Dynamics& d = p.dynamics;
  positive(p, "dynamics.mass_kg", d.mass_kg);
  for (int k = 0; k < 3; ++k) {
    positive(p, std::string("dynamics.inertia_kgm2") + kAxis[k], d.inertia_kgm2[k]);
    non_negative(p, std::string("dynamics.drag_n_s_per_m") + kAxis[k], d.drag_n_s_per_m[k]);
  }
  // principal moments of a real body obey the triangle inequality
  for (int k = 0; k < 3; ++k) {
    const double jk = d.inertia_kgm2[k];
    const double others = d.inertia_kgm2[(k + 1) % 3] + d.inertia_kgm2[(k + 2) % 3];
    if (jk > others)
      fail(p, std::string("dynamics.inertia_kgm2") + kAxis[k], jk,
           "<= the sum of the other two principal moments");
  }
  positive(p, "dynamics.diagonal_m", d.diagonal_m);
  positive(p, "dynamics.motor_f_max_n", d.motor_f_max_n);
  positive(p, "dynamics.motor_tau_s", d.motor_tau_s);
  positive(p, "dynamics.yaw_moment_m", d.yaw_moment_m);
  positive(p, "dynamics.gravity_m_s2", d.gravity_m_s2);
  if (!(p.f_max_total_n() > p.hover_thrust_n()))
    fail(p, "dynamics.motor_f_max_n", d.motor_f_max_n,
         "4 x motor_f_max_n > mass_kg x gravity_m_s2 = " + std::to_string(p.hover_thrust_n()) +
             " N (thrust-to-weight above 1)");

  const RateControl& r = p.rate;
  for (int k = 0; k < 3; ++k) {
    positive(p, std::string("rate.kp_1_s") + kAxis[k], r.kp_1_s[k]);
    non_negative(p, std::string("rate.ki_1_s2") + kAxis[k], r.ki_1_s2[k]);
    non_negative(p, std::string("rate.kd") + kAxis[k], r.kd[k]);
  }
  non_negative(p, "rate.integral_limit_rad", r.integral_limit_rad);

  const Control& c = p.control;
  positive(p, "control.omega_cmd_max_rad_s", c.omega_cmd_max_rad_s);
  positive(p, "control.policy_dt_s", c.policy_dt_s);
  if (c.substeps < 1) fail(p, "control.substeps", c.substeps, ">= 1");

  const Termination& t = p.termination;
  finite(p, "termination.min_altitude_m", t.min_altitude_m);
  positive(p, "termination.omega_sanity_rad_s", t.omega_sanity_rad_s);
}

}  // namespace gear::physics
