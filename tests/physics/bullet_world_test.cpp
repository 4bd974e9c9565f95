// Tests of physics/bullet_world.cpp: the plant alone (Bullet rigid bodies, no controller).
#include "physics/bullet_world.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gear::physics {
namespace {

const Eigen::Vector3d kJ(5e-4, 7e-4, 8e-4);  // gear_fpv principal inertia
constexpr double kMass = 0.46, kG = 9.81, kDt = 1e-3;

struct Body {
  Eigen::Vector3d p, v, w_b;
  Eigen::Quaterniond q;
};
Body get(const BulletWorld& w, int b) {
  Body s;
  w.get_state(b, s.p, s.v, s.q, s.w_b);
  return s;
}

// world-frame angular momentum R J ω_b over 1 s at `rate` about a non-principal axis
double max_momentum_drift(Gyroscopic mode, const Eigen::Vector3d& axis, double rate = 10.0) {
  BulletWorld world(kG, mode);
  const int b = world.add_body(kMass, kJ);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()));
  const Eigen::Vector3d w0 = axis.normalized() * rate;
  world.set_state(b, Eigen::Vector3d(0, 0, 100), Eigen::Vector3d::Zero(), q0, w0);
  const Eigen::Vector3d L0 = q0 * kJ.cwiseProduct(w0);
  double worst = 0;
  for (int k = 0; k < 1000; ++k) {
    world.step(kDt);
    const Body s = get(world, b);
    const Eigen::Vector3d L = s.q * kJ.cwiseProduct(s.w_b);
    worst = std::max(worst, (L - L0).norm() / L0.norm());
  }
  return worst;
}

TEST(BulletWorld, TorqueFreeBodyConservesWorldAngularMomentum) {
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 1, 0),
                                     Eigen::Vector3d(1, 0, 1), Eigen::Vector3d(0, 1, 1)}) {
    EXPECT_LT(max_momentum_drift(Gyroscopic::momentum_conserving, axis), 1e-3)
        << axis.transpose();
  }
}

// the rate update's rotation is a Taylor series up to |ω| dt = 0.2 and the closed form
// above. At 150 rad/s (series, near its bound) and 300 rad/s (closed form) the drift is
// the three-iteration scheme's own, growing with |ω| dt: 1.25e-3 and 9.2e-3, the same with
// the closed form at every rate; a wrong sign or coefficient in either branch gives O(1).
TEST(BulletWorld, FastSpinDriftIsTheSchemesOwnOnBothSidesOfTheSeriesBound) {
  EXPECT_LT(max_momentum_drift(Gyroscopic::momentum_conserving, Eigen::Vector3d(1, 2, 3), 150.0),
            2e-3);
  EXPECT_LT(max_momentum_drift(Gyroscopic::momentum_conserving, Eigen::Vector3d(1, 2, 3), 300.0),
            1.5e-2);
}

// ω̇_b = -J⁻¹ (ω × Jω) by central differences: the gyroscopic term is really applied (in
// both modes; a vanishing term would leave ω_b constant). Both schemes are first order, so
// the derivative carries an O(dt |ω|) = 1e-2 relative error.
TEST(BulletWorld, GyroscopicTermFollowsEulersEquations) {
  for (const Gyroscopic mode : {Gyroscopic::momentum_conserving, Gyroscopic::bullet_implicit_body}) {
    BulletWorld world(kG, mode);
    const int b = world.add_body(kMass, kJ);
    world.set_state(b, Eigen::Vector3d(0, 0, 100), Eigen::Vector3d::Zero(),
                    Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 2, 3).normalized() * 10.0);
    for (int k = 0; k < 50; ++k) world.step(kDt);
    const Eigen::Vector3d w_prev = get(world, b).w_b;
    world.step(kDt);
    const Eigen::Vector3d w_mid = get(world, b).w_b;
    world.step(kDt);
    const Eigen::Vector3d w_next = get(world, b).w_b;
    const Eigen::Vector3d w_dot = (w_next - w_prev) / (2 * kDt);
    const Eigen::Vector3d euler = -(w_mid.cross(kJ.cwiseProduct(w_mid))).cwiseQuotient(kJ);
    EXPECT_GT(euler.norm(), 5.0);  // the test is not vacuous
    EXPECT_LT((w_dot - euler).norm() / euler.norm(), 2e-2) << static_cast<int>(mode);
  }
}

// a constant torque about a principal axis, from rest: ω(t) = J⁻¹ τ t (no gyroscopic term
// while ω stays on the axis); a torque of half the size gives half the rate
TEST(BulletWorld, AppliedTorqueFromRestGivesLinearRate) {
  for (int axis = 0; axis < 3; ++axis) {
    BulletWorld world(kG);
    const int b = world.add_body(kMass, kJ);
    world.set_state(b, Eigen::Vector3d(0, 0, 100), Eigen::Vector3d::Zero(),
                    Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
    float tau[3] = {0, 0, 0};
    tau[axis] = 2e-3f;  // N·m: 4 rad/s² about x
    const float up[3] = {0, 0, static_cast<float>(kMass * kG)};
    for (int k = 1; k <= 200; ++k) {
      world.apply(b, up, tau);
      world.step(kDt);
      if (k % 50 == 0) {
        const Body s = get(world, b);
        const double want = 2e-3 / kJ[axis] * k * kDt;
        EXPECT_NEAR(s.w_b[axis], want, 1e-4 * want + 1e-6) << "axis " << axis << " step " << k;
        EXPECT_NEAR((s.w_b - s.w_b[axis] * Eigen::Vector3d::Unit(axis)).norm(), 0.0, 1e-6);
        // the body turned through ½ (τ/J) t (t + dt) about that axis: Bullet's semi-implicit
        // Euler turns by the already updated rate (½ (τ/J) t² in continuous time)
        const double t = k * kDt, angle = 0.5 * 2e-3 / kJ[axis] * t * (t + kDt);
        EXPECT_NEAR(s.q.angularDistance(Eigen::Quaterniond::Identity()), angle, 2e-3 * angle + 1e-6);
      }
    }
  }
}

TEST(BulletWorld, FreeFallMatchesClosedForm) {
  BulletWorld world(kG);
  const int b = world.add_body(kMass, kJ);
  const Eigen::Vector3d p0(1, -2, 50), v0(3, 0.5, 2);
  world.set_state(b, p0, v0, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  const double t = 2.0;
  for (int k = 0; k < 2000; ++k) world.step(kDt);
  const Body s = get(world, b);
  const Eigen::Vector3d g(0, 0, -kG);
  const Eigen::Vector3d p_exact = p0 + v0 * t + 0.5 * g * t * t;
  const Eigen::Vector3d v_exact = v0 + g * t;
  EXPECT_LT((s.p - p_exact).norm() / (p_exact - p0).norm(), 1e-3);
  EXPECT_LT((s.v - v_exact).norm() / v_exact.norm(), 1e-3);
}

TEST(BulletWorld, BodyNeverSleepsWhileHovering) {
  BulletWorld world(kG);
  const int b = world.add_body(kMass, kJ);
  world.set_state(b, Eigen::Vector3d(0, 0, 2), Eigen::Vector3d::Zero(),
                  Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  const float lift[3] = {0, 0, static_cast<float>(kMass * kG)}, no_torque[3] = {0, 0, 0};
  for (int k = 0; k < 10000; ++k) {  // 10 s at rest: Bullet would put it to sleep after 2 s
    world.apply(b, lift, no_torque);
    world.step(kDt);
    ASSERT_TRUE(world.awake(b)) << "asleep at step " << k;
  }
  // still integrated: a push moves it as F/m says (exact for constant force)
  const Body before = get(world, b);
  const float push[3] = {0, 0, static_cast<float>(2 * kMass * kG)};
  for (int k = 0; k < 100; ++k) {
    world.apply(b, push, no_torque);
    world.step(kDt);
  }
  EXPECT_NEAR(get(world, b).v.z() - before.v.z(), kG * 0.1, 1e-4);
}

TEST(BulletWorld, DisabledBodiesAreFrozenOthersMove) {
  BulletWorld world(kG);
  const int a = world.add_body(kMass, kJ), b = world.add_body(kMass, kJ);
  for (int i : {a, b})
    world.set_state(i, Eigen::Vector3d(i, 0, 10), Eigen::Vector3d(1, 0, 0),
                    Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 1));
  world.set_enabled(a, false);
  EXPECT_FALSE(world.enabled(a));
  const Body a0 = get(world, a);
  for (int k = 0; k < 100; ++k) world.step(kDt);
  const Body a1 = get(world, a), b1 = get(world, b);
  EXPECT_EQ(a1.p, a0.p);
  EXPECT_EQ(a1.v, a0.v);
  EXPECT_LT(b1.p.z(), 10.0);
  world.set_enabled(a, true);
  world.step(kDt);
  EXPECT_LT(get(world, a).v.z(), 0.0);
}

}  // namespace
}  // namespace gear::physics
