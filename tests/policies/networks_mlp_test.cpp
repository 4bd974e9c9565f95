// Tests of policies/networks_mlp.cpp: FiLM starts as the identity (the command has no
// effect until the generator learns), the multi-head output picks the task's head, and
// shapes are checked. Gradients are covered per variant in variants_test.cpp.
#include <gtest/gtest.h>

#include "net_test_util.h"

namespace gear::policies {
namespace {

using namespace testing;

MlpSpec film_spec() {
  MlpSpec s;
  s.in_dim = 9;
  s.x_rows = iota(0, 6);
  s.c_rows = iota(6, 9);
  s.hidden = 8;
  s.film_hidden = 5;
  s.out_dim = 2;
  return s;
}

TEST(MlpNet, FilmIsIdentityAtInitThenConditions) {
  auto net = make_mlp<double>(film_spec());
  Rng rng(1);
  Vec<double> theta(net->param_count());
  net->init(theta.data(), rng);
  Mat<double> x = randn(9, 4, rng), x2 = x;
  x2.bottomRows(3) = randn(3, 4, rng);  // another command
  const Eigen::VectorXi task = Eigen::VectorXi::Zero(4);
  EXPECT_EQ(run(*net, theta, x, task), run(*net, theta, x2, task));
  theta = init_params(*net, rng, 0.3);
  EXPECT_GT((run(*net, theta, x, task) - run(*net, theta, x2, task)).norm(), 1e-3);
}

TEST(MlpNet, MultiHeadSelectsTheTaskHead) {
  MlpSpec s = film_spec();
  s.c_rows.clear();
  s.x_rows = iota(0, 9);
  s.out_dim = 1;
  s.head = HeadKind::multi_value;
  s.heads = 4;
  auto net = make_mlp<double>(s);
  Rng rng(2);
  const Vec<double> theta = init_params(*net, rng, 0.3);
  Mat<double> x = randn(9, 1, rng);
  Mat<double> xs = x.replicate(1, 4);
  Eigen::VectorXi task(4);
  task << 0, 1, 2, 3;
  const Mat<double> y = run(*net, theta, xs, task);
  for (int k = 1; k < 4; ++k) EXPECT_NE(y(0, k), y(0, 0));
  Eigen::VectorXi one(1);
  one << 2;
  EXPECT_EQ(run(*net, theta, x, one)(0, 0), y(0, 2));
}

TEST(MlpNet, ChecksShapes) {
  auto net = make_mlp<double>(film_spec());
  Rng rng(3);
  const Vec<double> theta = init_params(*net, rng, 0.0);
  auto c = net->make_cache();
  Mat<double> x = randn(8, 3, rng), y(2, 3);
  EXPECT_THROW(net->forward(theta.data(), x, Eigen::VectorXi::Zero(3), *c, y), std::invalid_argument);
  MlpSpec bad = film_spec();
  bad.layers = 0;
  EXPECT_THROW(make_mlp<double>(bad), std::invalid_argument);
}

}  // namespace
}  // namespace gear::policies
