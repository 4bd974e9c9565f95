// Tests of policies/networks_xing.cpp: each column goes through its own task's encoder
// (and, in the critic, its own task's value MLP) whatever the batch composition, and a
// batch of one task leaves the other tasks' parameters without gradient.
#include <gtest/gtest.h>

#include "net_test_util.h"

namespace gear::policies {
namespace {

using namespace testing;

XingSpec spec(bool actor) {
  XingSpec s;
  s.in_dim = 7;
  s.hidden = 8;
  s.layers = 2;
  s.tasks = 4;
  s.actor = actor;
  s.out_dim = actor ? 3 : 1;
  return s;
}

TEST(XingNet, ColumnsIndependentOfBatchComposition) {
  for (bool actor : {true, false}) {
    auto net = make_xing<double>(spec(actor));
    Rng rng(1);
    const Vec<double> theta = init_params(*net, rng, 0.2);
    const Mat<double> x = randn(7, 9, rng);
    Eigen::VectorXi task(9);
    task << 0, 3, 1, 1, 2, 0, 3, 3, 2;
    const Mat<double> y = run(*net, theta, x, task);
    for (int j = 0; j < 9; ++j) {
      Eigen::VectorXi t(1);
      t << task(j);
      EXPECT_LT((run(*net, theta, x.col(j), t) - y.col(j)).norm(), 1e-12);
    }
    // and the task matters
    Eigen::VectorXi other = task;
    other(0) = 2;
    EXPECT_GT((run(*net, theta, x, other).col(0) - y.col(0)).norm(), 1e-6);
  }
}

TEST(XingNet, OtherTasksGetNoGradient) {
  for (bool actor : {true, false}) {
    auto net = make_xing<double>(spec(actor));
    Rng rng(2);
    const Vec<double> theta = init_params(*net, rng, 0.2);
    const Mat<double> x = randn(7, 5, rng);
    const Eigen::VectorXi task = Eigen::VectorXi::Constant(5, 1);
    auto c = net->make_cache();
    Mat<double> y(net->out_dim(), 5);
    net->forward(theta.data(), x, task, *c, y);
    Vec<double> g = Vec<double>::Zero(theta.size());
    net->backward(theta.data(), Mat<double>::Ones(net->out_dim(), 5), *c, g.data(), nullptr);
    for (const auto& b : net->layout().blocks()) {
      const double n = g.segment(b.offset, b.size()).norm();
      const bool task_part = b.name.rfind("task_encoder", 0) == 0 || b.name.rfind("critic", 0) == 0;
      if (!task_part) continue;
      const char k = b.name[b.name.rfind("task_encoder", 0) == 0 ? 12 : 6];
      if (k == '1') EXPECT_GT(n, 0.0) << b.name;
      else EXPECT_EQ(n, 0.0) << b.name;
    }
  }
}

}  // namespace
}  // namespace gear::policies
