// Tests of physics/motor_lag.h: exact discretisation of the first-order thrust lag.
#include "physics/motor_lag.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gear::physics {
namespace {

TEST(MotorLag, MatchesClosedFormForAHeldCommand) {
  const double tau = 0.017, dt = 1e-3;
  const MotorLag lag(tau, dt);
  const Eigen::Vector4d f0(0.0, 1.0, 4.0, 2.5), cmd(3.0, 0.5, 0.0, 2.5);
  Eigen::Vector4d f = f0;
  for (int k = 1; k <= 100; ++k) {
    f = lag.step(f, cmd);
    const Eigen::Vector4d exact = cmd + (f0 - cmd) * std::exp(-k * dt / tau);
    ASSERT_LT((f - exact).cwiseAbs().maxCoeff(), 1e-12) << "step " << k;
  }
  // one time constant reaches 1 - 1/e of the step
  Eigen::Vector4d g = Eigen::Vector4d::Zero();
  for (int k = 0; k < 17; ++k) g = lag.step(g, Eigen::Vector4d::Ones());
  EXPECT_NEAR(g[0], 1.0 - std::exp(-1.0), 1e-12);
}

}  // namespace
}  // namespace gear::physics
