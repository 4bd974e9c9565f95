// Tests of harness/env_core.cpp: default starts of each task, perturbation scaling, the
// start action, and the step bookkeeping (return, horizon, physics terminations).
#include "harness/env_core.h"
#include "harness/observation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gear::harness {
namespace {

TEST(EnvCore, DefaultStartsOfEachTask) {
  const physics::QuadParams p = physics::gear_fpv();
  const StartRanges r;
  const TaskParams tp;
  Rng rng(5);
  for (int k = 0; k < 200; ++k) {
    TaskGeometry g;
    physics::QuadState s;
    draw_start(Task::hover, r, tp, 1.0, p, rng, g, s);
    EXPECT_LE((s.p_w - g.anchor_w).norm(), r.hover_offset_m + 1e-9);
    EXPECT_GE(s.p_w.z(), kMinStartAltitudeM);
    EXPECT_LE(std::abs(g.anchor_w.x()), r.anchor_xy_m);
    EXPECT_LE(std::abs(g.anchor_w.z() - r.altitude_m), r.altitude_jitter_m);
    EXPECT_LE(s.v_w.norm(), r.speed_m_s + 1e-12);
    EXPECT_LE(s.omega_b.norm(), r.rate_rad_s + 1e-12);
    EXPECT_LE(std::acos(std::min(1.0, s.R_wb()(2, 2))), r.tilt_rad + 1e-9);

    draw_start(Task::rotate, r, tp, 0.0, p, rng, g, s);  // unperturbed
    const Eigen::Vector3d d = g.anchor_w - s.p_w;
    EXPECT_NEAR(d.norm(), tp.rotate_radius_m, 1e-9);
    // facing the centre, level, at rest
    EXPECT_NEAR(s.R_wb().col(0).dot(d.normalized()), 1.0, 1e-9);
    EXPECT_EQ(s.v_w.norm(), 0.0);
    EXPECT_NEAR(s.motor_thrust_n.sum(), p.hover_thrust_n(), 1e-9);

    for (Task t : {Task::flip, Task::roll}) {
      draw_start(t, r, tp, 0.0, p, rng, g, s);
      EXPECT_TRUE(s.p_w.isApprox(g.anchor_w));
      EXPECT_NEAR(std::atan2(s.R_wb()(1, 0), s.R_wb()(0, 0)), g.psi_w, 1e-9);
      EXPECT_NEAR(s.R_wb()(2, 2), 1.0, 1e-12);
    }
  }
}

TEST(EnvCore, StartActionReproducesTheStartThrust) {
  const physics::QuadParams p = physics::gear_fpv();
  physics::QuadState s;
  s.motor_thrust_n.setConstant(p.hover_thrust_n() / 4);
  const Eigen::Vector4d a = start_action(s, p);
  EXPECT_NEAR(0.5 * (a[0] + 1) * p.f_max_total_n(), p.hover_thrust_n(), 1e-9);
  EXPECT_EQ(a.tail<3>().norm(), 0.0);
}

TEST(EnvCore, StepBookkeeping) {
  EpisodeSpec spec;
  spec.cmd = Command{Task::hover, 0};
  spec.task_params.horizon_s = 0.03;  // 3 steps
  spec.params = physics::gear_fpv();
  spec.geometry.anchor_w = Eigen::Vector3d(0, 0, 3);
  spec.start.p_w = spec.geometry.anchor_w;
  EnvCore core;
  core.begin(spec, Rng(1), 0.01);
  EXPECT_EQ(core.horizon_steps(), 3);
  const physics::QuadState s = spec.start;
  StepOutcome o1 = core.after_step(s, ExitStatus::running);
  EXPECT_NEAR(o1.reward, 72.0, 1e-6);  // perfect hover state
  EXPECT_FALSE(o1.terminated || o1.truncated);
  core.after_step(s, ExitStatus::running);
  const StepOutcome o3 = core.after_step(s, ExitStatus::running);
  EXPECT_TRUE(o3.truncated);
  EXPECT_FALSE(o3.terminated);
  EXPECT_EQ(o3.exit, ExitStatus::success);
  EXPECT_NEAR(core.episode_return(), 3 * 72.0, 1e-5);

  core.begin(spec, Rng(1), 0.01);
  const StepOutcome crash = core.after_step(s, ExitStatus::crash_low);
  EXPECT_TRUE(crash.terminated);
  EXPECT_FALSE(crash.truncated);
  EXPECT_EQ(crash.exit, ExitStatus::crash_low);
  core.begin(spec, Rng(1), 0.01);
  physics::QuadState bad = s;
  bad.p_w.x() = std::nan("");
  const StepOutcome nan = core.after_step(bad, ExitStatus::nan);
  EXPECT_TRUE(nan.terminated);
  EXPECT_EQ(nan.exit, ExitStatus::nan);
  EXPECT_EQ(nan.reward, 0.0);
  EXPECT_EQ(core.episode_return(), 0.0);
}

// a sensor bias shifts what the actor sees by exactly the episode's constant, every step;
// the critic keeps the clean state
TEST(EnvCore, SensorBiasShiftsTheActorObservationOnly) {
  EpisodeSpec spec;
  spec.cmd = Command{Task::hover, 0};
  spec.params = physics::gear_fpv();
  spec.geometry.anchor_w = Eigen::Vector3d(0, 0, 3);
  spec.start.p_w = Eigen::Vector3d(0.3, -0.2, 3.1);
  EnvCore clean, biased;
  clean.begin(spec, Rng(1), 0.01);
  for (int k = 0; k < 9; ++k) spec.obs_bias[k] = 0.01 * (k + 1) * (k % 2 ? -1 : 1);
  biased.begin(spec, Rng(1), 0.01);
  const physics::QuadParams nominal = physics::gear_fpv();
  float a0[obs::kActorDim], a1[obs::kActorDim], c0[obs::kCriticDim], c1[obs::kCriticDim];
  for (int step = 0; step < 2; ++step) {
    clean.observe(spec.start, nominal, nullptr, a0, c0);
    biased.observe(spec.start, nominal, nullptr, a1, c1);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a1[obs::kPRel + k] - a0[obs::kPRel + k], spec.obs_bias[k], 1e-6);
      EXPECT_NEAR(a1[obs::kVRel + k] - a0[obs::kVRel + k], spec.obs_bias[3 + k], 1e-6);
      EXPECT_NEAR(a1[obs::kOmegaRel + k] - a0[obs::kOmegaRel + k], spec.obs_bias[6 + k], 1e-6);
    }
    for (int k = 0; k < obs::kCriticDim; ++k) EXPECT_EQ(c0[k], c1[k]) << k;
  }
}

}  // namespace
}  // namespace gear::harness
