// Tests of physics/rate_controller.cpp: the control law, and the closed-loop step responses
// of the 1000 Hz rate loop (controller -> mixer -> motor lag -> Bullet body).
#include "physics/rate_controller.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "physics/batch_sim.h"

namespace gear::physics {
namespace {

TEST(RateController, GyroscopicFeedForwardAtZeroError) {
  const Eigen::Vector3d J(5e-4, 7e-4, 8e-4);
  RateController rc(gear_fpv().rate, J, 1e-3);
  const Eigen::Vector3d w(3.0, -4.0, 5.0);
  const Eigen::Vector3d tau = rc.update(w, w);
  EXPECT_LT((tau - w.cross(J.cwiseProduct(w))).norm(), 1e-15);
}

TEST(RateController, ProportionalIntegralAndDerivativeTerms) {
  RateControl g;
  g.kp_1_s = {10, 20, 30};
  g.ki_1_s2 = {100, 0, 0};
  g.kd = {0, 0, 0.5};
  g.integral_limit_rad = 0.003;
  const Eigen::Vector3d J(1e-3, 2e-3, 4e-3);
  const double dt = 1e-3;
  RateController rc(g, J, dt);
  // first call: P + I (no derivative memory yet)
  Eigen::Vector3d tau = rc.update(Eigen::Vector3d(1, 1, 0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(tau.x(), 1e-3 * (10 * 1 + 100 * 1e-3), 1e-15);
  EXPECT_NEAR(tau.y(), 2e-3 * 20, 1e-15);
  EXPECT_NEAR(tau.z(), 0.0, 1e-15);
  // the integral saturates at the limit
  for (int k = 0; k < 10; ++k) tau = rc.update(Eigen::Vector3d(1, 1, 0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(tau.x(), 1e-3 * (10 + 100 * 0.003), 1e-15);
  // derivative on the measured rate: rising yaw rate opposes itself (about z only)
  tau = rc.update(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.01));
  const double expected_z = 4e-3 * (30 * -0.01 - 0.5 * 0.01 / dt);
  EXPECT_NEAR(tau.z(), expected_z, 1e-12);
  rc.reset();
  tau = rc.update(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.01));
  EXPECT_NEAR(tau.z(), 4e-3 * 30 * -0.01, 1e-15);
}

struct StepResult {
  double t90_s = -1;     // first time the rate reaches 90 % of the step
  double overshoot = 0;  // (peak - step) / step
  double final = 0;      // rate at the end
  double cross = 0;      // largest rate on the other two axes
};

// 10 rad/s step on one axis from hover, read out at 1 kHz (policy_dt = physics dt)
StepResult step_response(QuadParams p, int axis, double step = 10.0, double seconds = 0.3) {
  p.control.policy_dt_s = 0.001;
  p.control.substeps = 1;
  BatchSim sim(1, 1, p);
  QuadState s0;
  s0.p_w = {0, 0, 5};
  s0.motor_thrust_n.setConstant(p.hover_thrust_n() / 4);
  sim.reset(0, p, s0);
  Eigen::Matrix4Xd a = Eigen::Matrix4Xd::Zero(4, 1);
  a(0, 0) = p.hover_thrust_n();
  a(1 + axis, 0) = step;
  StepResult r;
  double peak = 0;
  const int n = static_cast<int>(seconds / 0.001 + 0.5);
  for (int k = 1; k <= n; ++k) {
    sim.step(a);
    EXPECT_EQ(sim.status(0), ExitStatus::running);
    const Eigen::Vector3d w = sim.state(0).omega_b;
    peak = std::max(peak, w[axis]);
    if (r.t90_s < 0 && w[axis] >= 0.9 * step) r.t90_s = k * 0.001;
    for (int o = 0; o < 3; ++o)
      if (o != axis) r.cross = std::max(r.cross, std::abs(w[o]));
    r.final = w[axis];
  }
  r.overshoot = (peak - step) / step;
  std::printf("%s axis %d: t90 %.3f s, overshoot %.3f, final %.3f, cross %.3f\n", p.name.c_str(), axis,
              r.t90_s, r.overshoot, r.final, r.cross);
  return r;
}

// Bounds (motor lag, mixer saturation and Bullet included) at the measured nominal values
// plus a margin, on both sides, so that a halved torque (t90 ≈ 62 ms for roll) or a
// missing motor lag fails. Measured (gear_fpv): roll t90 36 ms, overshoot 18.3 %; pitch
// 44 ms, 15.4 %; yaw 54 ms, 8.5 %. Crazyflie: roll/pitch 38 ms, 19.8 %; yaw 179 ms, 2.6 %.
// All settle within 1 % by 300 ms.
TEST(RateController, RollStepResponse) {
  const StepResult r = step_response(gear_fpv(), 0);
  EXPECT_GE(r.t90_s, 0.031);
  EXPECT_LE(r.t90_s, 0.041);
  EXPECT_LT(r.overshoot, 0.21);
  EXPECT_NEAR(r.final, 10.0, 0.1);
  EXPECT_LT(r.cross, 0.5);
}

TEST(RateController, PitchStepResponse) {
  const StepResult r = step_response(gear_fpv(), 1);
  EXPECT_GE(r.t90_s, 0.038);
  EXPECT_LE(r.t90_s, 0.050);
  EXPECT_LT(r.overshoot, 0.18);
  EXPECT_NEAR(r.final, 10.0, 0.1);
  EXPECT_LT(r.cross, 0.5);
}

TEST(RateController, YawStepResponse) {
  const StepResult r = step_response(gear_fpv(), 2);
  EXPECT_GE(r.t90_s, 0.047);
  EXPECT_LE(r.t90_s, 0.062);
  EXPECT_LT(r.overshoot, 0.10);
  EXPECT_NEAR(r.final, 10.0, 0.1);
  EXPECT_LT(r.cross, 0.5);
}

TEST(RateController, CrazyflieStepResponses) {
  const StepResult roll = step_response(crazyflie(), 0);
  EXPECT_GE(roll.t90_s, 0.033);
  EXPECT_LE(roll.t90_s, 0.044);
  EXPECT_LT(roll.overshoot, 0.23);
  const StepResult pitch = step_response(crazyflie(), 1);
  EXPECT_GE(pitch.t90_s, 0.033);
  EXPECT_LE(pitch.t90_s, 0.044);
  EXPECT_LT(pitch.overshoot, 0.23);
  // yaw is authority-bound on this airframe: 4 x 0.006 m x 0.081 N at hover / 2.93e-5 kg·m²
  // = 66 rad/s², so 9 rad/s needs >= 136 ms; allow that plus the lag and ramp-down
  const StepResult yaw = step_response(crazyflie(), 2, 10.0, 0.5);
  EXPECT_GT(yaw.t90_s, 0.136);
  EXPECT_LE(yaw.t90_s, 0.195);
  EXPECT_LT(yaw.overshoot, 0.15);
  EXPECT_NEAR(yaw.final, 10.0, 0.1);
}

}  // namespace
}  // namespace gear::physics
