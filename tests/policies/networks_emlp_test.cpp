// Tests of policies/networks_emlp.cpp: both conditionings start as the identity, FiLM
// before grouping modulates raw coordinates (x and y of a pair differently) while IFiLM
// scales whole fields, and bad specs are refused. Symmetry and gradients of the full
// variants are in variants_test.cpp.
#include <gtest/gtest.h>

#include "net_test_util.h"

namespace gear::policies {
namespace {

using namespace testing;

// 2 scalars, 2 pairs, 3 command rows; invariant 2-dim output
EmlpSpec spec(EmlpConditioning cond) {
  EmlpSpec s;
  s.in_dim = 9;
  s.s_rows = {0, 1};
  s.z_pairs = {{2, 3}, {4, 5}};
  s.cond = cond;
  s.c_rows = {6, 7, 8};
  if (cond == EmlpConditioning::film_before_grouping) s.film_rows = iota(0, 6);
  s.scalars = 4;
  s.fields = 3;
  s.film_hidden = 5;
  s.out_s_rows = {0, 1};
  s.out_dim = 2;
  return s;
}

TEST(EmlpNet, ConditioningIsIdentityAtInit) {
  for (auto cond : {EmlpConditioning::film_before_grouping, EmlpConditioning::ifilm}) {
    auto net = make_emlp<double>(spec(cond));
    Rng rng(1);
    Vec<double> theta(net->param_count());
    net->init(theta.data(), rng);
    Mat<double> x = randn(9, 5, rng), x2 = x;
    x2.bottomRows(3) = randn(3, 5, rng);
    const Eigen::VectorXi task = Eigen::VectorXi::Zero(5);
    EXPECT_EQ(run(*net, theta, x, task), run(*net, theta, x2, task));
    theta = init_params(*net, rng, 0.3);
    EXPECT_GT((run(*net, theta, x, task) - run(*net, theta, x2, task)).norm(), 1e-3);
  }
}

TEST(EmlpNet, VectorReadoutFillsItsRows) {
  EmlpSpec s = spec(EmlpConditioning::none);
  s.s_rows = {0, 1, 6, 7, 8};
  s.c_rows.clear();
  s.out_dim = 4;
  s.out_s_rows = {0, 3};
  s.out_z_pairs = {{1, 2}};
  auto net = make_emlp<double>(s);
  Rng rng(2);
  const Vec<double> theta = init_params(*net, rng, 0.3);
  const Mat<double> x = randn(9, 3, rng);
  const Mat<double> y = run(*net, theta, x, Eigen::VectorXi::Zero(3));
  EXPECT_GT(y.row(1).norm(), 1e-6);
  EXPECT_GT(y.row(2).norm(), 1e-6);
  // zero vector inputs give a zero vector output (no bias on ρ₁)
  Mat<double> x0 = x;
  x0.middleRows(2, 4).setZero();
  const Mat<double> y0 = run(*net, theta, x0, Eigen::VectorXi::Zero(3));
  EXPECT_LT(y0.middleRows(1, 2).norm(), 1e-12);
}

TEST(EmlpNet, RefusesInconsistentSpecs) {
  EmlpSpec s = spec(EmlpConditioning::none);
  s.out_s_rows = {0};  // output row 1 not covered
  EXPECT_THROW(make_emlp<double>(s), std::invalid_argument);
  s = spec(EmlpConditioning::film_before_grouping);
  s.film_rows.clear();
  EXPECT_THROW(make_emlp<double>(s), std::invalid_argument);
  s = spec(EmlpConditioning::none);
  s.z_pairs.clear();
  EXPECT_THROW(make_emlp<double>(s), std::invalid_argument);
}

}  // namespace
}  // namespace gear::policies
