// Tests of policies/adam.cpp: Adam against the textbook update computed in double, and
// global-norm clipping.
#include "policies/adam.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gear::policies {
namespace {

TEST(Adam, MatchesReferenceUpdate) {
  const int n = 5;
  Adam adam(n);
  Eigen::VectorXf theta = Eigen::VectorXf::LinSpaced(n, -1, 1);
  Eigen::VectorXd th = theta.cast<double>(), m = Eigen::VectorXd::Zero(n), v = m;
  const double lr = 0.01, b1 = 0.9, b2 = 0.999, eps = 1e-8;
  for (int t = 1; t <= 20; ++t) {
    Eigen::VectorXf g(n);
    for (int i = 0; i < n; ++i) g(i) = static_cast<float>(std::sin(t * (i + 1)));
    adam.step(theta, g, lr);
    const Eigen::VectorXd gd = g.cast<double>();
    m = b1 * m + (1 - b1) * gd;
    v = b2 * v + (1 - b2) * gd.cwiseAbs2();
    const Eigen::VectorXd mh = m / (1 - std::pow(b1, t)), vh = v / (1 - std::pow(b2, t));
    th.array() -= lr * mh.array() / (vh.array().sqrt() + eps);
  }
  EXPECT_EQ(adam.steps(), 20);
  EXPECT_LT((theta.cast<double>() - th).cwiseAbs().maxCoeff(), 1e-5);
  Eigen::VectorXf wrong(n + 1);
  EXPECT_THROW(adam.step(wrong, wrong, lr), std::invalid_argument);
}

TEST(Adam, ClipGradNorm) {
  Eigen::VectorXf g(2);
  g << 3, 4;
  EXPECT_NEAR(clip_grad_norm(g, 10.0), 5.0, 1e-6);
  EXPECT_FLOAT_EQ(g(0), 3.f);  // under the bound: untouched
  EXPECT_NEAR(clip_grad_norm(g, 1.0), 5.0, 1e-6);
  EXPECT_NEAR(g.norm(), 1.0, 1e-6);
  EXPECT_NEAR(g(0) / g(1), 0.75, 1e-6);  // direction kept
  g << 3, 4;
  clip_grad_norm(g, 0.0);  // off
  EXPECT_FLOAT_EQ(g(1), 4.f);
}

}  // namespace
}  // namespace gear::policies
