// Tests of policies/heads.cpp: head selection by task, its gradient reaching only the
// selected head, bad task indices refused, and the Gaussian head's log-std tying.
#include "policies/heads.h"

#include <gtest/gtest.h>

namespace gear::policies {
namespace {

TEST(Heads, SelectAndScatterByTask) {
  Mat<double> heads(4, 3);
  heads << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12;
  Eigen::VectorXi task(3);
  task << 3, 0, 2;
  Mat<double> v(1, 3);
  select_heads<double>(heads, task, v);
  EXPECT_EQ(v(0), 10);
  EXPECT_EQ(v(1), 2);
  EXPECT_EQ(v(2), 9);
  Mat<double> dv(1, 3), dh;
  dv << 0.5, -1, 2;
  scatter_heads<double>(dv, task, dh, 4);
  Mat<double> expect = Mat<double>::Zero(4, 3);
  expect(3, 0) = 0.5;
  expect(0, 1) = -1;
  expect(2, 2) = 2;
  EXPECT_EQ(dh, expect);
  task(1) = 4;
  EXPECT_THROW(select_heads<double>(heads, task, v), std::invalid_argument);
  task(1) = -1;
  EXPECT_THROW(scatter_heads<double>(dv, task, dh, 4), std::invalid_argument);
}

TEST(Heads, GaussianLogStdTying) {
  GaussianHead h;
  h.param_of_action = {0, 1, 1, 2};
  h.params = 3;
  h.offset = 2;
  std::vector<float> theta = {9, 9, -0.1f, -0.2f, -0.3f};
  Vec<float> ls;
  h.log_std(theta.data(), ls);
  EXPECT_EQ(ls.size(), 4);
  EXPECT_FLOAT_EQ(ls(1), -0.2f);
  EXPECT_FLOAT_EQ(ls(2), -0.2f);
  std::vector<float> g(5, 0.f);
  Vec<float> d(4);
  d << 1, 2, 3, 4;
  h.accumulate(d, g.data());
  EXPECT_FLOAT_EQ(g[2], 1.f);
  EXPECT_FLOAT_EQ(g[3], 5.f);  // both tied actions
  EXPECT_FLOAT_EQ(g[4], 4.f);
  EXPECT_FLOAT_EQ(g[0], 0.f);
}

}  // namespace
}  // namespace gear::policies
