// Tests of policies/graph.cpp: the ops of the reference interpreter, the builder's shape
// checks, and — the point of the graph — that every variant's traced actor reproduces
// Agent::act_mean, with and without the reflection canonicalisation.
#include "policies/graph.h"

#include <gtest/gtest.h>

#include "harness/observation.h"
#include "tests/policies/perturbed_agent.h"

namespace gear::policies {
namespace {

namespace obs = harness::obs;

// observations with a valid one-hot, every task, scalars of both signs
Eigen::MatrixXf observations(int n, std::uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXf o(obs::kActorDim, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < obs::kActorDim; ++i) o(i, j) = static_cast<float>(rng.normal());
    for (int k = 0; k < 4; ++k) o(obs::kCmd + k, j) = k == j % 4 ? 1.f : 0.f;
    o(obs::kCmdScalar, j) = static_cast<float>(2 * rng.normal());
  }
  return o;
}

TEST(Graph, OpsMatchTheirDefinitions) {
  Graph g(obs::kActorDim);
  const int a = g.rows(0, 0, 3);
  const int b = g.gather(0, {5, 4, 3});
  Eigen::MatrixXf w(2, 3);
  w << 1, 2, 3, -1, 0, 1;
  const int d = g.dense(a, w, Eigen::Vector2f(0.5f, -0.5f));
  const int f = g.affine(b, Eigen::Vector3f(1, 2, 3), Eigen::Vector3f(2, 2, -1));
  const int e = g.unary(GraphOp::elu, g.concat({d, g.add(a, b), g.mul(a, f)}));
  g.set_output(e);
  Eigen::VectorXf o = Eigen::VectorXf::Zero(obs::kActorDim);
  o.head(6) << 1, -2, 3, 4, 5, -6;
  const Eigen::VectorXf y = g.run(o);
  ASSERT_EQ(y.size(), 8);
  // a = [1, −2, 3], b = [−6, 5, 4]; dense: [1 − 4 + 9 + 0.5, −1 + 3 − 0.5]; add: a + b;
  // mul: a ⊙ f with f = (b + [1, 2, 3]) ⊙ [2, 2, −1] = [−10, 14, −7]; then ELU
  const float pre[8] = {6.5f, 1.5f, -5, 3, 7, -10, -28, -21};
  for (int i = 0; i < 8; ++i)
    EXPECT_FLOAT_EQ(y(i), pre[i] > 0 ? pre[i] : std::exp(pre[i]) - 1) << i;
}

TEST(Graph, SelectTaskAndMirrorReadTheObservation) {
  Graph g(obs::kActorDim);
  std::vector<int> c;
  for (int k = 0; k < 4; ++k) c.push_back(g.affine(g.rows(0, 0, 2), float(k), 1.0f));
  g.mirror(g.select_task(c), Eigen::Vector2f(1, -1));
  Eigen::VectorXf o = Eigen::VectorXf::Zero(obs::kActorDim);
  o.head(2) << 1, 2;
  for (int k = 0; k < 4; ++k) {
    o.segment(obs::kCmd, 4).setZero();
    o(obs::kCmd + k) = 1;
    for (float s : {1.0f, -1.0f}) {
      o(obs::kCmdScalar) = s;
      const bool reflect = (k == 2 || k == 3) && s < 0;
      EXPECT_EQ(graph_reflected(o.data()), reflect);
      const Eigen::VectorXf y = g.run(o);
      EXPECT_EQ(y(0), 1 + k);
      EXPECT_EQ(y(1), reflect ? -(2 + k) : 2 + k);
    }
  }
}

TEST(Graph, RefusesBadShapes) {
  Graph g(4);
  EXPECT_THROW(g.gather(0, {4}), std::invalid_argument);
  EXPECT_THROW(g.dense(0, Eigen::MatrixXf::Zero(2, 3), Eigen::VectorXf::Zero(2)),
               std::invalid_argument);
  EXPECT_THROW(g.add(0, g.rows(0, 0, 2)), std::invalid_argument);
  EXPECT_THROW(g.select_task({0, 0}), std::invalid_argument);
  EXPECT_THROW(g.unary(GraphOp::add, 0), std::invalid_argument);
  EXPECT_THROW(g.run(Eigen::VectorXf::Zero(3)), std::invalid_argument);
}

TEST(Graph, EveryVariantsActorMatchesActMean) {
  const Eigen::MatrixXf o = observations(64, 7);
  for (const auto& v : variants()) {
    for (bool mirror : {false, true}) {
      SCOPED_TRACE(v.name + (mirror ? " mirror" : ""));
      const auto a = perturbed_agent(v.name, mirror, o, 11);
      Eigen::MatrixXf mean(obs::kActionDim, o.cols());
      a->act_mean(o, mean);
      const Graph g = a->actor_graph();
      double worst = 0;
      for (Eigen::Index j = 0; j < o.cols(); ++j)
        worst = std::max(worst, static_cast<double>((g.run(o.col(j)) - mean.col(j)).cwiseAbs().maxCoeff()));
      EXPECT_LE(worst, 1e-5);
      EXPECT_GT(mean.cwiseAbs().maxCoeff(), 1e-3);  // not a trivially zero network
    }
  }
}

}  // namespace
}  // namespace gear::policies
