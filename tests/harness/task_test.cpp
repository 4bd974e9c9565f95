// Tests of harness/task.cpp: reward factors for hand-computed states of each task,
// world-yaw invariance of the relative state, success/error on constructed trajectories.
#include "harness/task.h"

#include <gtest/gtest.h>

#include <cmath>

#include "physics/rng.h"

namespace gear::harness {
namespace {

constexpr double kPi = 3.141592653589793;
using physics::QuadState;

Eigen::Quaterniond yaw_pitch_roll(double yaw, double nose_up, double roll) {
  // nose-up pitch is a negative rotation about body y (body y points left)
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(-nose_up, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

QuadState level_at(const Eigen::Vector3d& p, double yaw) {
  QuadState s;
  s.p_w = p;
  s.q_wb = yaw_pitch_roll(yaw, 0, 0);
  return s;
}

TaskTracker started(Task task, double scalar, const TaskGeometry& g, const QuadState& s,
                    TaskParams tp = {}) {
  TaskTracker t;
  t.begin(Command{task, scalar}, g, tp, s);
  return t;
}

RewardTerms reward_at(const TaskTracker& t, const QuadState& s) {
  return t.reward(s, relative_state(s, t.reference(s)));
}

TEST(TaskReward, KernelIsOneOverOnePlusKx) {
  EXPECT_DOUBLE_EQ(kernel_h(0.0, 10), 1.0);
  EXPECT_DOUBLE_EQ(kernel_h(0.5, 2), 0.5);
  EXPECT_DOUBLE_EQ(kernel_h(3.0, 0.1), 1.0 / 1.3);
}

TEST(TaskReward, HoverPerfectStateGivesTheMaximum) {
  TaskGeometry g{Eigen::Vector3d(1, -2, 3), 0.7};
  const QuadState s = level_at(g.anchor_w, 0.7);
  const TaskTracker t = started(Task::hover, 0, g, s);
  const RewardTerms r = reward_at(t, s);
  EXPECT_NEAR(r.pos, 2, 1e-12);
  EXPECT_NEAR(r.lin, 3, 1e-12);
  EXPECT_NEAR(r.ang, 3, 1e-12);
  EXPECT_NEAR(r.cmd, 2, 1e-12);
  EXPECT_NEAR(r.task, 2, 1e-6);
  EXPECT_NEAR(r.total(), 72, 1e-5);
}

TEST(TaskReward, HoverHandComputed) {
  TaskGeometry g{Eigen::Vector3d(0, 0, 3), 0.2};
  QuadState s = level_at(Eigen::Vector3d(0.3, 0.4, 3), 0.5);  // 0.5 m off, yaw error 0.3
  s.v_w = Eigen::Vector3d(0, 0, 0.1);
  s.omega_b = Eigen::Vector3d(0, 0, 1);
  const TaskTracker t = started(Task::hover, 0, g, s);
  const RewardTerms r = reward_at(t, s);
  // ‖p_rel‖² = 0.25, ‖v_rel‖² = 0.01, ‖ω_rel‖² = 1, attitude error 0.3 rad
  EXPECT_NEAR(r.pos, 1 / 1.25 + 1 / 3.5, 1e-12);
  EXPECT_NEAR(r.lin, 1 / 1.01 + 1 / 1.1 + 1 / 2.0, 1e-12);
  EXPECT_NEAR(r.ang, 1 / 1.1 + 1 / 2.0 + 1 / 11.0, 1e-12);
  EXPECT_NEAR(r.cmd, 2, 1e-12);
  EXPECT_NEAR(r.task, 1 / 1.3 + 1 / 4.0, 1e-9);
  EXPECT_NEAR(r.total(), r.pos * r.lin * r.ang * r.cmd * r.task, 1e-12);
}

TEST(TaskReward, RotateHandComputed) {
  // centre at the origin (z = 3), drone 1.4 m west of it facing east, moving north-ward
  // tangentially (body +y) at 3 m/s while 4 m/s is commanded
  const TaskGeometry g{Eigen::Vector3d(0, 0, 3), 0.0};
  QuadState s = level_at(Eigen::Vector3d(-1.4, 0, 3), 0.0);
  s.v_w = Eigen::Vector3d(0, 3, 0);
  const TaskTracker t = started(Task::rotate, 4.0, g, s);
  const Reference ref = t.reference(s);
  EXPECT_NEAR(ref.psi_des, 0.0, 1e-12);
  EXPECT_TRUE(ref.p_des_w.isApprox(Eigen::Vector3d(-1.2, 0, 3)));
  EXPECT_TRUE(ref.v_des_w.isApprox(Eigen::Vector3d(0, 4, 0)));
  EXPECT_NEAR(ref.omega_des_b.z(), -4 / 1.2, 1e-12);
  const RewardTerms r = reward_at(t, s);
  // p_rel = [0.2, 0, 0], v_rel = [0, 1, 0], ω_rel = [0, 0, −10/3], v_tan − v = −1
  const double w2 = 100.0 / 9.0;
  EXPECT_NEAR(r.pos, 1 / 1.04 + 1 / 1.4, 1e-12);
  EXPECT_NEAR(r.lin, 1 / 2.0 + 1 / 11.0 + 1 / 101.0, 1e-12);
  EXPECT_NEAR(r.ang, 1 / (1 + 0.1 * w2) + 1 / (1 + w2) + 1 / (1 + 10 * w2), 1e-12);
  EXPECT_NEAR(r.cmd, 1 / 2.0 + 1 / 11.0, 1e-12);
  EXPECT_NEAR(r.task, 2.0, 1e-12);

  // yawed 90° away from the centre: the centre offset shows up in p_rel,y
  const QuadState yawed = level_at(s.p_w, kPi / 2);
  const RewardTerms ry = reward_at(t, yawed);
  EXPECT_NEAR(ry.task, 1 / (1 + 0.1 * 0.04) + 1 / 1.04, 1e-9);
}

TEST(TaskReward, FlipHandComputedAtStart) {
  const TaskGeometry g{Eigen::Vector3d(1, 1, 3), 0.4};
  const QuadState s = level_at(g.anchor_w, 0.4);
  const TaskTracker t = started(Task::flip, 5.0, g, s);
  const Reference ref = t.reference(s);
  // the start point is on the loop; the loop tangent there is forward (e_ψ)
  EXPECT_TRUE(ref.p_des_w.isApprox(g.anchor_w));
  EXPECT_TRUE(ref.v_des_w.isApprox(2.5 * Eigen::Vector3d(std::cos(0.4), std::sin(0.4), 0)));
  EXPECT_TRUE(ref.omega_des_b.isApprox(Eigen::Vector3d(0, -5, 0)));
  const RewardTerms r = reward_at(t, s);
  EXPECT_NEAR(r.pos, 2, 1e-12);
  EXPECT_NEAR(r.lin, 1 / 7.25 + 1 / 63.5 + 1 / 626.0, 1e-12);  // ‖v_rel‖² = 6.25
  EXPECT_NEAR(r.ang, 1 / 3.5 + 1 / 26.0 + 1 / 251.0, 1e-12);   // ‖ω_rel‖² = 25
  EXPECT_NEAR(r.cmd, 1 / 26.0 + 1 / 251.0, 1e-12);             // (0 − 5)²
  EXPECT_NEAR(r.task, 2.0, 1e-12);
}

TEST(TaskReward, FlipReferenceAtTheTopOfTheLoop) {
  const TaskGeometry g{Eigen::Vector3d(0, 0, 3), 0.0};
  const QuadState s0 = level_at(g.anchor_w, 0.0);
  const TaskTracker t = started(Task::flip, 4.0, g, s0);
  QuadState top = s0;
  top.p_w = Eigen::Vector3d(0.1, 0.3, 4.2);  // above the loop top, off the plane
  top.q_wb = yaw_pitch_roll(0, kPi, 0);      // upside down
  const Reference ref = t.reference(top);
  EXPECT_TRUE(ref.p_des_w.isApprox(Eigen::Vector3d(0.5 * 0.1 / std::hypot(0.1, 0.7), 0,
                                                   3.5 + 0.5 * 0.7 / std::hypot(0.1, 0.7))));
  // moving backwards (−x) across the top
  EXPECT_LT(ref.v_des_w.x(), -1.9);
}

TEST(TaskReward, FlipTurnsIntoHoverAfterItsLoop) {
  const TaskGeometry g{Eigen::Vector3d(0, 0, 3), 0.0};
  QuadState s = level_at(g.anchor_w, 0.0);
  TaskTracker t = started(Task::flip, 5.0, g, s);
  // turn nose-up in steps of 0.3 rad with a rate error of 1 rad/s until one loop is done
  s.omega_b = Eigen::Vector3d(0, -4, 0);
  int loop_steps = 0;
  for (double a = 0.3; a < 2 * kPi + 0.05; a += 0.3) {
    s.q_wb = yaw_pitch_roll(0, a, 0);
    EXPECT_TRUE(t.looping());
    EXPECT_EQ(t.obs_scalar(), 5.0);
    t.update(s);
    ++loop_steps;
  }
  ASSERT_FALSE(t.looping());
  EXPECT_TRUE(t.complete(s));
  // after the loop: hover at the start point, command shown as 0, command met
  s.p_w = Eigen::Vector3d(0.2, 0, 3.5);
  s.omega_b = Eigen::Vector3d(0, -2, 0);
  const Reference ref = t.reference(s);
  EXPECT_TRUE(ref.p_des_w.isApprox(g.anchor_w));
  EXPECT_TRUE(ref.v_des_w.isZero());
  EXPECT_TRUE(ref.omega_des_b.isZero());
  EXPECT_EQ(t.obs_scalar(), 0.0);
  const RewardTerms r = reward_at(t, s);
  EXPECT_NEAR(r.cmd, 2.0, 1e-12);
  // attitude kernel of the hover (the drone is a little past upright), not the loop's 2
  EXPECT_LT(r.task, 2.0);
  EXPECT_GT(r.task, 1.5);
  // Ang.Err counts the loop's steps only: recovery steps at ω_y = −2 do not change it
  EXPECT_NEAR(t.mean_rate_error_rad_s(), 1.0, 1e-9);
  for (int k = 0; k < 10; ++k) t.update(s);
  EXPECT_NEAR(t.mean_rate_error_rad_s(), 1.0, 1e-9);
  EXPECT_GT(loop_steps, 20);
}

TEST(TaskReward, RollHandComputedAtStart) {
  const TaskGeometry g{Eigen::Vector3d(0, 0, 3), -1.0};
  QuadState s = level_at(g.anchor_w, -1.0);
  s.omega_b = Eigen::Vector3d(5, 0, 0);
  const TaskTracker t = started(Task::roll, 2.0, g, s);
  EXPECT_TRUE(t.reference(s).omega_des_b.isApprox(Eigen::Vector3d(15, 0, 0)));
  const RewardTerms r = reward_at(t, s);
  EXPECT_NEAR(r.pos, 2, 1e-12);
  EXPECT_NEAR(r.lin, 3, 1e-12);
  EXPECT_NEAR(r.ang, 1 / 11.0 + 1 / 101.0 + 1 / 1001.0, 1e-12);  // ‖ω_rel‖² = 100
  EXPECT_NEAR(r.cmd, 1 / 5.0 + 1 / 41.0, 1e-12);                 // (0 − 2)²
  EXPECT_NEAR(r.task, 2.0, 1e-12);
  // upside down across the roll axis: R_rel[0,0] = 1 still; pitched 90°: R_rel[0,0] = 0
  QuadState pitched = s;
  pitched.q_wb = yaw_pitch_roll(-1.0, kPi / 2, 0);
  EXPECT_NEAR(reward_at(t, pitched).task, 1 / 2.0 + 1 / 11.0, 1e-9);
}

TEST(TaskReward, RollRateBrakesNearTheEnd) {
  const TaskGeometry g{Eigen::Vector3d(0, 0, 3), 0.0};
  QuadState s = level_at(g.anchor_w, 0.0);
  TaskTracker t = started(Task::roll, -1.0, g, s);
  // roll to φ = −2π + 0.3 in small steps: n = −1 − φ/2π = −0.3/2π
  const int steps = 100;
  for (int k = 1; k <= steps; ++k) {
    s.q_wb = yaw_pitch_roll(0, 0, (-2 * kPi + 0.3) * k / steps);
    t.update(s);
  }
  EXPECT_NEAR(t.roll_rad(), -2 * kPi + 0.3, 1e-9);
  EXPECT_NEAR(t.remaining_turns(), -0.3 / (2 * kPi), 1e-9);
  EXPECT_NEAR(t.obs_scalar(), t.remaining_turns(), 1e-15);
  EXPECT_NEAR(t.reference(s).omega_des_b.x(), -3.0 * 0.3, 1e-9);
}

// ---------------------------------------------------------------------------------------
// world-yaw invariance (paper §III-D): rotating state, targets and ψ_des about world z
// leaves the relative state unchanged, for every task and along trajectories

QuadState rotate_world(const QuadState& s, double th) {
  const Eigen::AngleAxisd Rz(th, Eigen::Vector3d::UnitZ());
  QuadState r = s;
  r.p_w = Rz * s.p_w;
  r.v_w = Rz * s.v_w;
  r.q_wb = Eigen::Quaterniond(Rz) * s.q_wb;
  return r;
}

QuadState random_state(Rng& rng) {
  QuadState s;
  s.p_w = Eigen::Vector3d(rng.symmetric(3), rng.symmetric(3), rng.uniform(1, 5));
  s.v_w = Eigen::Vector3d(rng.symmetric(3), rng.symmetric(3), rng.symmetric(3));
  s.q_wb = Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalized();
  s.omega_b = Eigen::Vector3d(rng.symmetric(8), rng.symmetric(8), rng.symmetric(8));
  return s;
}

TEST(TaskRelativeState, WorldYawRotationLeavesItUnchanged) {
  Rng rng(42);
  const double scalars[kTaskCount] = {0, 5, 3, -2.5};
  for (int trial = 0; trial < 50; ++trial) {
    for (Task task : kAllTasks) {
      const double th = rng.symmetric(kPi);
      TaskGeometry g{Eigen::Vector3d(rng.symmetric(2), rng.symmetric(2), 3), rng.symmetric(kPi)};
      TaskGeometry gr{Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()) * g.anchor_w, g.psi_w + th};
      QuadState s = random_state(rng);
      TaskTracker a = started(task, scalars[static_cast<int>(task)], g, s);
      TaskTracker b = started(task, scalars[static_cast<int>(task)], gr, rotate_world(s, th));
      for (int step = 0; step < 5; ++step) {
        const QuadState sr = rotate_world(s, th);
        const RelativeState ra = relative_state(s, a.reference(s));
        const RelativeState rb = relative_state(sr, b.reference(sr));
        EXPECT_LT((ra.p_rel - rb.p_rel).norm(), 1e-9) << to_string(task);
        EXPECT_LT((ra.v_rel - rb.v_rel).norm(), 1e-9) << to_string(task);
        EXPECT_LT((ra.omega_rel - rb.omega_rel).norm(), 1e-9) << to_string(task);
        EXPECT_LT((ra.R_rel - rb.R_rel).norm(), 1e-9) << to_string(task);
        EXPECT_NEAR(a.reward(s, ra).total(), b.reward(sr, rb).total(), 1e-9) << to_string(task);
        // a small random motion, identical in both worlds
        s.q_wb = (s.q_wb * Eigen::Quaterniond(Eigen::AngleAxisd(
                               0.3, Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal())
                                        .normalized())))
                     .normalized();
        s.p_w += 0.05 * s.v_w;
        a.update(s);
        b.update(rotate_world(s, th));
      }
      EXPECT_NEAR(a.pitch_change_rad(), b.pitch_change_rad(), 1e-9);
      EXPECT_NEAR(a.roll_rad(), b.roll_rad(), 1e-9);
    }
  }
}

TEST(TaskRelativeState, RRelThirdColumnIsWorldUpInBody) {
  Rng rng(7);
  for (int k = 0; k < 20; ++k) {
    const QuadState s = random_state(rng);
    Reference ref;
    ref.psi_des = rng.symmetric(kPi);
    const RelativeState r = relative_state(s, ref);
    EXPECT_LT((r.R_rel.col(2) - s.R_wb().transpose().col(2)).norm(), 1e-12);
  }
}

// ---------------------------------------------------------------------------------------
// success and primary error on constructed trajectories

TEST(TaskSuccess, HoverPositionAndAttitudeThresholds) {
  const TaskGeometry g{Eigen::Vector3d(0, 0, 3), 1.0};
  const QuadState s0 = level_at(Eigen::Vector3d(1, 0, 3), 0);
  const TaskTracker t = started(Task::hover, 0, g, s0);
  const double deg = kPi / 180;
  const QuadState pass = level_at(g.anchor_w + Eigen::Vector3d(0.06, 0.06, 0.0), 1.0 + 9 * deg);
  EXPECT_TRUE(t.success(pass));
  EXPECT_NEAR(t.error(pass), std::hypot(0.06, 0.06), 1e-12);
  EXPECT_EQ(t.exit_status(ExitStatus::running, pass), ExitStatus::success);
  EXPECT_FALSE(t.success(level_at(g.anchor_w + Eigen::Vector3d(0, 0, 0.11), 1.0)));
  EXPECT_FALSE(t.success(level_at(g.anchor_w, 1.0 + 11 * deg)));
  QuadState tilted = level_at(g.anchor_w, 1.0);
  tilted.q_wb = yaw_pitch_roll(1.0, 0, 11 * deg);
  EXPECT_FALSE(t.success(tilted));
  EXPECT_EQ(t.exit_status(ExitStatus::running, tilted), ExitStatus::timeout);
  EXPECT_EQ(t.exit_status(ExitStatus::crash_low, pass), ExitStatus::crash_low);
  // settled needs low speed and rates as well
  EXPECT_TRUE(t.complete(pass));
  QuadState moving = pass;
  moving.v_w = Eigen::Vector3d(0.5, 0, 0);
  EXPECT_FALSE(t.complete(moving));
}

TEST(TaskSuccess, FlipCumulativePitchAndRateError) {
  const TaskGeometry g{Eigen::Vector3d(0, 0, 3), 2.0};
  for (const double final_pitch : {3.0, 3.3, 6.4}) {
    QuadState s = level_at(g.anchor_w, 2.0);
    TaskTracker t = started(Task::flip, 5.0, g, s);
    const int steps = 80;
    for (int k = 1; k <= steps; ++k) {
      s.q_wb = yaw_pitch_roll(2.0, final_pitch * k / steps, 0);
      s.omega_b = Eigen::Vector3d(0, -4.0, 0);  // 1 rad/s short of the command
      t.update(s);
    }
    EXPECT_NEAR(t.pitch_change_rad(), final_pitch, 1e-9);
    EXPECT_EQ(t.success(s), final_pitch > kPi) << final_pitch;
    EXPECT_EQ(t.complete(s), final_pitch > 2 * kPi) << final_pitch;
    EXPECT_NEAR(t.error(s), 1.0, 1e-12);
  }
}

TEST(TaskSuccess, RollFinalAngleWithinTolerance) {
  const TaskGeometry g{Eigen::Vector3d(0, 0, 3), 0.5};
  for (const double N : {3.0, -2.0}) {
    for (const double miss : {0.2, -0.2, 0.3, -0.3}) {
      QuadState s = level_at(g.anchor_w, 0.5);
      TaskTracker t = started(Task::roll, N, g, s);
      const double final_phi = 2 * kPi * N + miss;
      const int steps = 200;
      for (int k = 1; k <= steps; ++k) {
        s.q_wb = yaw_pitch_roll(0.5, 0, final_phi * k / steps);
        t.update(s);
      }
      EXPECT_NEAR(t.roll_rad(), final_phi, 1e-9);
      EXPECT_NEAR(t.error(s), std::abs(miss), 1e-9);
      EXPECT_EQ(t.success(s), std::abs(miss) < 0.26) << N << " " << miss;
      EXPECT_EQ(t.complete(s), std::abs(miss) < 0.26);
    }
  }
}

TEST(TaskSuccess, RotateMeanRadiusAndSpeedError) {
  const TaskGeometry g{Eigen::Vector3d(1, 2, 3), 0.0};
  for (const double radius : {1.2 + 0.09, 1.2 - 0.09, 1.2 + 0.11, 1.2 - 0.11}) {
    QuadState s = level_at(g.anchor_w + Eigen::Vector3d(-radius, 0, 0), 0.0);
    TaskTracker t = started(Task::rotate, 4.0, g, s);
    for (int k = 0; k < 100; ++k) {
      const double th = kPi - 0.03 * k;  // clockwise around the centre, as v > 0 turns
      const Eigen::Vector3d out(std::cos(th), std::sin(th), 0);
      s.p_w = g.anchor_w + radius * out;
      s.v_w = 3.5 * Eigen::Vector3d(std::sin(th), -std::cos(th), 0);
      t.update(s);
    }
    EXPECT_NEAR(t.mean_radius_error_m(), std::abs(radius - 1.2), 1e-9);
    EXPECT_NEAR(t.error(s), 0.5, 1e-9);
    EXPECT_EQ(t.success(s), std::abs(radius - 1.2) < 0.1) << radius;
    EXPECT_FALSE(t.complete(s));
  }
}

// an episode that ends before its first measured step (e.g. a non-finite action at once)
// reports the start state's error, not the empty mean's 0 (a perfect Ang.Err / speed error,
// and an SCD of 0 for episodes that all failed)
TEST(TaskSuccess, NoStepMeasuredGivesTheStartStatesError) {
  const TaskGeometry g{Eigen::Vector3d(1, 2, 3), 0.0};
  QuadState s = level_at(g.anchor_w, 0.0);
  s.omega_b = Eigen::Vector3d(0, -1.5, 0);
  EXPECT_NEAR(started(Task::flip, 5.0, g, s).error(s), 3.5, 1e-12);  // |1.5 − 5|
  QuadState r = level_at(g.anchor_w + Eigen::Vector3d(-1.2, 0, 0), 0.0);
  EXPECT_NEAR(started(Task::rotate, 4.0, g, r).error(r), 4.0, 1e-12);  // at rest: |0 − 4|
  r.v_w = Eigen::Vector3d(0, 1.0, 0);  // along the tangent of a v > 0 turn at (−R, 0): +y
  EXPECT_NEAR(started(Task::rotate, 4.0, g, r).error(r), 3.0, 1e-12);
}

TEST(TaskSuccess, HorizonDefaults) {
  EXPECT_DOUBLE_EQ(default_horizon_s(Task::hover), 5.0);
  EXPECT_DOUBLE_EQ(default_horizon_s(Task::flip), 2.5);
  EXPECT_DOUBLE_EQ(default_horizon_s(Task::roll), 4.0);
  EXPECT_DOUBLE_EQ(default_horizon_s(Task::rotate), 5.0);
  const QuadState s;
  EXPECT_EQ(started(Task::roll, 1, TaskGeometry{}, s).horizon_steps(0.01), 400);
  TaskParams tp;
  tp.horizon_s = 1.234;
  EXPECT_EQ(started(Task::hover, 0, TaskGeometry{}, s, tp).horizon_steps(0.01), 123);
}

}  // namespace
}  // namespace gear::harness
