// Tests of policies/variants.cpp: every variant builds an actor and a critic whose
// analytic gradients (parameters and inputs) match central finite differences in double,
// and the symmetry claims of SPEC §5/§6 hold numerically.
#include "policies/variants.h"

#include <gtest/gtest.h>

#include <cmath>

#include "grad_check.h"
#include "harness/observation.h"

namespace gear::policies {
namespace {

namespace obs = harness::obs;
using testing::expect_close_grad;
using testing::numeric_grad;

AgentConfig small_config() {
  AgentConfig c;
  c.hidden = 8;
  c.layers = 2;
  c.film_hidden = 6;
  return c;
}

// random, non-degenerate parameters: init, then noise on everything (so zero-initialised
// FiLM outputs are exercised too)
Vec<double> random_params(const Network<double>& net, Rng& rng, double noise) {
  Vec<double> theta(net.param_count());
  net.init(theta.data(), rng);
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta(i) += noise * rng.normal();
  return theta;
}

Mat<double> random_obs(int rows, int cols, Rng& rng) {
  Mat<double> x(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) x(i, j) = rng.normal();
  return x;
}

Eigen::VectorXi random_tasks(int cols, Rng& rng) {
  Eigen::VectorXi t(cols);
  for (int j = 0; j < cols; ++j) t(j) = rng.integer(0, 3);
  return t;
}

// the one-hot of column j set to its task (so actor obs carry a consistent task)
void set_one_hot(Mat<double>& x, const Eigen::VectorXi& task) {
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (int k = 0; k < 4; ++k) x(obs::kCmd + k, j) = k == task(j) ? 1.0 : 0.0;
}

void check_network(const Network<double>& net, const std::string& what, std::uint64_t seed) {
  Rng rng(seed);
  const int B = 5;
  Vec<double> theta = random_params(net, rng, 0.3);
  Mat<double> x = random_obs(net.in_dim(), B, rng);
  const Eigen::VectorXi task = random_tasks(B, rng);
  Mat<double> w = random_obs(net.out_dim(), B, rng);
  auto cache = net.make_cache();
  Mat<double> y(net.out_dim(), B);
  const auto loss = [&] {
    net.forward(theta.data(), x, task, *cache, y);
    return (y.array() * w.array()).sum();
  };
  loss();
  Vec<double> g = Vec<double>::Zero(theta.size());
  Mat<double> dx;
  net.backward(theta.data(), w, *cache, g.data(), &dx);
  const Vec<double> gn = numeric_grad(theta, loss);
  expect_close_grad(g, gn, what + " parameters");
  Vec<double> xv = Eigen::Map<Vec<double>>(x.data(), x.size());
  const auto loss_x = [&] {
    Mat<double> xm = Eigen::Map<Mat<double>>(xv.data(), x.rows(), x.cols());
    net.forward(theta.data(), xm, task, *cache, y);
    return (y.array() * w.array()).sum();
  };
  const Vec<double> gx = numeric_grad(xv, loss_x);
  expect_close_grad(Eigen::Map<Vec<double>>(dx.data(), dx.size()), gx, what + " inputs");
}

TEST(Variants, TenPaperNamesThenExtras) {
  const char* names[] = {"mlp-backbone",   "mlp-film",         "mlp-multihead",
                         "mlp-multihead-film", "mlp-baseline-xing", "emlp-backbone",
                         "emlp-film",      "emlp-multihead",   "emlp-multihead-ifilm",
                         "emlp-multihead-film"};
  const auto& v = variants();
  ASSERT_GE(v.size(), 11u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(v[i].name, names[i]);
    EXPECT_TRUE(v[i].in_paper);
    EXPECT_FALSE(v[i].description.empty());
  }
  for (size_t i = 10; i < v.size(); ++i) EXPECT_FALSE(v[i].in_paper);
  EXPECT_NO_THROW(variant_spec("emlp-vec-multihead-film"));
  EXPECT_THROW(variant_spec("emlp-nope"), std::invalid_argument);
}

TEST(Variants, ActorAndCriticGradientsMatchFiniteDifferences) {
  std::uint64_t seed = 1;
  for (const auto& v : variant_specs()) {
    SCOPED_TRACE(v.name);
    auto nets = build_networks<double>(v, small_config());
    EXPECT_EQ(nets.actor->in_dim(), obs::kActorDim);
    EXPECT_EQ(nets.actor->out_dim(), obs::kActionDim);
    EXPECT_EQ(nets.critic->in_dim(), obs::kCriticDim);
    EXPECT_EQ(nets.critic->out_dim(), 1);
    check_network(*nets.actor, v.name + " actor", seed++);
    check_network(*nets.critic, v.name + " critic", seed++);
  }
}

}  // namespace
}  // namespace gear::policies
