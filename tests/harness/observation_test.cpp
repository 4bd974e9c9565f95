// Tests of harness/observation.cpp: actor/critic layouts, noise only on s_rel, action
// mapping and its inverse.
#include "harness/observation.h"

#include <gtest/gtest.h>

namespace gear::harness {
namespace {

TEST(Observation, ActorLayoutIsColumnMajorRRelThenActionThenCmd) {
  RelativeState rel;
  rel.p_rel = {1, 2, 3};
  rel.v_rel = {4, 5, 6};
  rel.omega_rel = {7, 8, 9};
  rel.R_rel << 10, 11, 12, 13, 14, 15, 16, 17, 18;  // row-major literal
  float o[obs::kActorDim];
  write_actor_obs(rel, Eigen::Vector4d(-0.5, 0.1, 0.2, 0.3), Task::roll, -2.5, o);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(o[k], k + 1);
  // column 0 of R_rel = (10, 13, 16): its x-y part is the adjacent pair o[9], o[10]
  const float r[9] = {10, 13, 16, 11, 14, 17, 12, 15, 18};
  for (int k = 0; k < 9; ++k) EXPECT_EQ(o[obs::kRRel + k], r[k]);
  EXPECT_FLOAT_EQ(o[obs::kPrevAction], -0.5f);
  EXPECT_FLOAT_EQ(o[obs::kPrevAction + 3], 0.3f);
  const float onehot[4] = {0, 0, 1, 0};
  for (int k = 0; k < 4; ++k) EXPECT_EQ(o[obs::kCmd + k], onehot[k]);
  EXPECT_FLOAT_EQ(o[obs::kCmdScalar], -2.5f);
}

TEST(Observation, NoiseTouchesOnlyTheRelativeState) {
  float o[obs::kActorDim], n[obs::kActorDim];
  for (int k = 0; k < obs::kActorDim; ++k) o[k] = n[k] = 0.5f;
  Rng rng(3);
  add_observation_noise(ObservationNoise{}, rng, n);
  for (int k = 0; k < 18; ++k) {
    EXPECT_NE(n[k], o[k]);
    EXPECT_LT(std::abs(n[k] - o[k]), 0.3f);
  }
  for (int k = 18; k < obs::kActorDim; ++k) EXPECT_EQ(n[k], o[k]);
}

TEST(Observation, CriticAppendsMotorsAndParameterRatios) {
  const physics::QuadParams nominal = physics::gear_fpv();
  physics::QuadParams p = nominal;
  p.dynamics.mass_kg *= 1.1;
  p.dynamics.inertia_kgm2.y() *= 0.95;
  p.dynamics.motor_f_max_n *= 0.9;
  p.dynamics.drag_n_s_per_m.z() *= 1.05;
  physics::QuadState s;
  s.motor_thrust_n = Eigen::Vector4d(1, 2, 3, 4);
  float actor[obs::kActorDim], critic[obs::kCriticDim];
  for (int k = 0; k < obs::kActorDim; ++k) actor[k] = static_cast<float>(k);
  write_critic_obs(actor, s, p, nominal, critic);
  for (int k = 0; k < obs::kActorDim; ++k) EXPECT_EQ(critic[k], actor[k]);
  for (int k = 0; k < 4; ++k)
    EXPECT_FLOAT_EQ(critic[obs::kMotorThrust + k], (k + 1) / p.dynamics.motor_f_max_n);
  const float ratios[8] = {0.1f, 0, -0.05f, 0, -0.1f, 0, 0, 0.05f};
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(critic[obs::kParams + k], ratios[k], 1e-6);
}

TEST(Observation, ActionMappingAndInverse) {
  const physics::QuadParams p = physics::gear_fpv();
  const Eigen::Vector4d a(0.0, 0.5, -1.0, 0.25);
  const Eigen::Vector4d u = physical_action(a, p);
  EXPECT_NEAR(u[0], 0.5 * p.f_max_total_n(), 1e-12);
  EXPECT_NEAR(u[1], 10.0, 1e-12);
  EXPECT_NEAR(u[2], -20.0, 1e-12);
  EXPECT_NEAR(u[3], 5.0, 1e-12);
  EXPECT_TRUE(normalized_action(u[0], u.tail<3>(), p).isApprox(a));
  // clipped to [-1, 1] first
  const Eigen::Vector4d c = physical_action(Eigen::Vector4d(3, -2, 0, 0), p);
  EXPECT_NEAR(c[0], p.f_max_total_n(), 1e-12);
  EXPECT_NEAR(c[1], -20.0, 1e-12);
  EXPECT_NEAR(physical_action(Eigen::Vector4d(-1, 0, 0, 0), p)[0], 0.0, 1e-12);
}

}  // namespace
}  // namespace gear::harness
