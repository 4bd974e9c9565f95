// Tests of physics/mixer.cpp: X allocation and collective-first saturation.
#include "physics/mixer.h"

#include <gtest/gtest.h>

#include "physics/rng.h"

namespace gear::physics {
namespace {

const Dynamics kFpv = gear_fpv().dynamics;

TEST(Mixer, LayoutSigns) {
  const Mixer m(kFpv);
  EXPECT_NEAR(m.arm_m(), 0.149 / (2 * std::sqrt(2.0)), 1e-15);
  // left motors (0, 1) up: positive roll (body x); rear motors (1, 2) up: positive pitch
  // (body y, nose down with y to the left); motors 1, 3 up: positive yaw
  const Eigen::Vector3d roll = m.torque_b(Eigen::Vector4d(1, 1, 0, 0));
  const Eigen::Vector3d pitch = m.torque_b(Eigen::Vector4d(0, 1, 1, 0));
  const Eigen::Vector3d yaw = m.torque_b(Eigen::Vector4d(0, 1, 0, 1));
  EXPECT_GT(roll.x(), 0);
  EXPECT_NEAR(roll.y(), 0, 1e-15);
  EXPECT_NEAR(roll.z(), 0, 1e-15);
  EXPECT_GT(pitch.y(), 0);
  EXPECT_NEAR(pitch.x(), 0, 1e-15);
  EXPECT_GT(yaw.z(), 0);
  EXPECT_NEAR(yaw.x(), 0, 1e-15);
  EXPECT_NEAR(yaw.y(), 0, 1e-15);
  EXPECT_NEAR(yaw.z(), 2 * 0.05, 1e-15);
}

TEST(Mixer, UnsaturatedRequestsAreReproducedExactly) {
  const Mixer m(kFpv);
  Rng rng(3);
  for (int k = 0; k < 1000; ++k) {
    const double f_sum = rng.uniform(6.0, 12.0);
    const Eigen::Vector3d tau(rng.symmetric(0.05), rng.symmetric(0.05), rng.symmetric(0.02));
    const Eigen::Vector4d f = m.mix(f_sum, tau);
    ASSERT_GT(f.minCoeff(), 0.0);
    ASSERT_LT(f.maxCoeff(), kFpv.motor_f_max_n);
    EXPECT_NEAR(f.sum(), f_sum, 1e-12);
    EXPECT_LT((m.torque_b(f) - tau).norm(), 1e-13);
  }
}

TEST(Mixer, SaturationKeepsCollectiveThenRollPitchThenYaw) {
  const Mixer m(kFpv);
  const double f_max = kFpv.motor_f_max_n;
  Rng rng(5);
  int clipped = 0;
  for (int k = 0; k < 5000; ++k) {
    const double f_sum = rng.uniform(0.0, 4 * f_max);
    const Eigen::Vector3d tau(rng.symmetric(1.0), rng.symmetric(1.0), rng.symmetric(1.0));
    const Eigen::Vector4d f = m.mix(f_sum, tau);
    // motors inside their range, collective kept exactly
    ASSERT_GE(f.minCoeff(), 0.0);
    ASSERT_LE(f.maxCoeff(), f_max);
    ASSERT_NEAR(f.sum(), f_sum, 1e-12);
    const Eigen::Vector3d out = m.torque_b(f);
    // roll/pitch: same direction, never more than asked
    const Eigen::Vector2d rp_in = tau.head<2>(), rp_out = out.head<2>();
    EXPECT_LE(rp_out.norm(), rp_in.norm() + 1e-12);
    EXPECT_NEAR(rp_in.x() * rp_out.y() - rp_in.y() * rp_out.x(), 0.0, 1e-12);
    EXPECT_GE(rp_in.dot(rp_out), -1e-15);
    // yaw: same sign, never more than asked
    EXPECT_LE(std::abs(out.z()), std::abs(tau.z()) + 1e-12);
    EXPECT_GE(out.z() * tau.z(), -1e-15);
    // clipping only happens against a bound: roll/pitch against the roll/pitch-only mix,
    // yaw against the final one (yaw may move a saturated motor back inside its range)
    auto on_bound = [&](const Eigen::Vector4d& g) {
      return g.minCoeff() < 1e-12 || g.maxCoeff() > f_max - 1e-12;
    };
    if (rp_out.norm() < rp_in.norm() - 1e-9) {
      ++clipped;
      EXPECT_TRUE(on_bound(m.mix(f_sum, Eigen::Vector3d(tau.x(), tau.y(), 0.0))));
    }
    if (std::abs(out.z()) < std::abs(tau.z()) - 1e-9) {
      EXPECT_TRUE(on_bound(f)) << f.transpose();
    }
  }
  EXPECT_GT(clipped, 1000);  // the sweep does exercise saturation
}

TEST(Mixer, RollPitchHasPriorityOverYaw) {
  const Mixer m(kFpv);
  // a roll torque that fits on its own, with an impossible yaw request
  const Eigen::Vector3d tau(0.1, 0.0, 5.0);
  const Eigen::Vector4d f = m.mix(9.0, tau);
  const Eigen::Vector3d out = m.torque_b(f);
  EXPECT_NEAR(out.x(), 0.1, 1e-12);
  EXPECT_NEAR(out.y(), 0.0, 1e-12);
  EXPECT_GT(out.z(), 0.0);
  EXPECT_LT(out.z(), 5.0);
  EXPECT_NEAR(f.sum(), 9.0, 1e-12);
}

TEST(Mixer, CollectiveOutsideRangeIsClipped) {
  const Mixer m(kFpv);
  const Eigen::Vector4d hi = m.mix(100.0, Eigen::Vector3d(0.3, -0.2, 0.1));
  EXPECT_EQ(hi, Eigen::Vector4d::Constant(kFpv.motor_f_max_n));
  const Eigen::Vector4d lo = m.mix(-3.0, Eigen::Vector3d(0.3, -0.2, 0.1));
  EXPECT_EQ(lo, Eigen::Vector4d::Zero());
}

}  // namespace
}  // namespace gear::physics
