// Tests of deploy/graph_simplify.cpp: every rewrite leaves the graph's numbers unchanged
// (hand-built graphs for each rewrite and the rewrites it must not make, and the traced
// actors of every architecture family on recorded observations), and the GEAR actor loses
// nodes. "Unchanged" is up to float rounding here: the reference interpreter's Eigen
// product sums a dense layer of 3 rows in another order than one of 6; the exported C
// kernel sums every row in column order whatever the row count, so there it is exact.
#include "deploy/graph_simplify.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "harness/observation.h"
#include "tests/deploy/export_test_util.h"

namespace gear::deploy {
namespace {

using policies::Graph;
using policies::GraphOp;
namespace obs = harness::obs;

Eigen::VectorXf some_obs(int seed) {
  Eigen::VectorXf o = Eigen::VectorXf::Zero(obs::kActorDim);
  for (int i = 0; i < obs::kActorDim; ++i) o(i) = std::sin(0.7f * static_cast<float>(i + seed));
  o.segment(obs::kCmd, 4).setZero();
  o(obs::kCmd + seed % 4) = 1.0f;
  return o;
}

int count(const Graph& g, GraphOp op) {
  int n = 0;
  for (const auto& x : g.nodes()) n += x.op == op;
  return n;
}

void expect_same_numbers(const Graph& a, const Graph& b) {
  for (int s = 0; s < 8; ++s) {
    const Eigen::VectorXf o = some_obs(s);
    const Eigen::VectorXf x = a.run(o), y = b.run(o);
    ASSERT_EQ(x.size(), y.size());
    for (Eigen::Index i = 0; i < x.size(); ++i)
      EXPECT_NEAR(x(i), y(i), 1e-6f * (1.0f + std::abs(x(i)))) << "seed " << s << " row " << i;
  }
}

TEST(GraphSimplify, EachRewriteKeepsTheNumbers) {
  Graph g(obs::kActorDim);
  const Eigen::MatrixXf w = Eigen::MatrixXf::Random(6, obs::kActorDim);
  const Eigen::VectorXf b = Eigen::VectorXf::Random(6);
  const int d = g.dense(0, w, b);
  const int lo = g.gather(d, {2, 0, 1});                       // the dense layer is read
  const int hi = g.gather(d, {5, 3});                          // only through gathers:
  const int hi1 = g.gather(hi, {1, 0});                        // split; a gather of a gather
  const int same = g.affine(hi1, 0.0f, 1.0f);                  // identity affine
  const int dead = g.unary(GraphOp::tanh, g.dense(0, w, b));   // never read
  (void)dead;
  const int t = g.unary(GraphOp::elu, lo);
  const int out = g.concat({t, same});
  const int last = g.dense(out, Eigen::MatrixXf::Random(4, 5), Eigen::VectorXf::Random(4));
  g.set_output(last);
  const Graph s = simplify(g);
  expect_same_numbers(g, s);
  EXPECT_EQ(count(s, GraphOp::gather), 0);
  EXPECT_EQ(count(s, GraphOp::affine), 0);
  EXPECT_EQ(count(s, GraphOp::tanh), 0);
  EXPECT_EQ(count(s, GraphOp::dense), 3);  // the two halves of d, and the last layer
  // less: the dead layer, the identity affine (2 + 2 constants), d's unread row 4
  EXPECT_EQ(s.weight_count(), g.weight_count() - (6 * obs::kActorDim + 6) - 4 - (obs::kActorDim + 1));
}

TEST(GraphSimplify, LeavesWhatWouldCostMore) {
  Graph g(obs::kActorDim);
  const Eigen::MatrixXf w = Eigen::MatrixXf::Random(4, obs::kActorDim);
  const Eigen::VectorXf b = Eigen::VectorXf::Random(4);
  // read by a gather and by an add: not split
  const int d1 = g.dense(0, w, b);
  const int a = g.add(g.gather(d1, {3, 2, 1, 0}), d1);
  // gathers reading more rows than it has (5 > 4): not split
  const int d2 = g.dense(0, w, b);
  const int m = g.mul(g.gather(d2, {0, 1, 2, 3}), g.gather(d2, {0, 0, 1, 1}));
  g.set_output(g.add(a, m));
  const Graph s = simplify(g);
  expect_same_numbers(g, s);
  EXPECT_EQ(s.nodes().size(), g.nodes().size());
}

TEST(GraphSimplify, TracedActorsGiveTheSameNumbersWithFewerNodes) {
  const Eigen::MatrixXf& o = recorded_observations();
  for (auto& c : export_cases()) {
    SCOPED_TRACE(c.name);
    const Graph g = c.agent->actor_graph();
    const Graph s = simplify(g);
    EXPECT_LE(s.nodes().size(), g.nodes().size());
    if (c.name == "gear") {
      EXPECT_LT(s.nodes().size(), g.nodes().size());
    }
    for (Eigen::Index j = 0; j < o.cols(); j += 37) {
      const Eigen::VectorXf x = g.run(o.col(j)), y = s.run(o.col(j));
      ASSERT_LE((x - y).cwiseAbs().maxCoeff(), 1e-6f * (1.0f + x.cwiseAbs().maxCoeff()))
          << "observation " << j;
    }
  }
}

}  // namespace
}  // namespace gear::deploy
