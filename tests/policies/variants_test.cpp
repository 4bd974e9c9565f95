// Tests of policies/variants.cpp: every variant builds an actor and a critic whose
// analytic gradients (parameters and inputs) match central finite differences in double,
// and the symmetry claims of SPEC §5/§6 hold numerically.
#include "policies/variants.h"

#include <gtest/gtest.h>

#include <cmath>

#include "policies/equivariant.h"

#include "grad_check.h"
#include "harness/observation.h"
#include "harness/task.h"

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

// --- symmetry ---

// zeroes the output layer of the FiLM generator: FiLM back to the identity
void zero_film(const Network<double>& net, Vec<double>& theta) {
  for (const auto& b : net.layout().blocks())
    if (b.name.rfind("film.l2", 0) == 0) theta.segment(b.offset, b.size()).setZero();
}

// max over 100 random states and angles of |f(ρx) − ρ' f(x)|, where ρ' rotates the
// output pairs (none: invariance) — and the output scale, for context
struct Deviation {
  double max_dev = 0;
  double scale = 0;
};
Deviation symmetry_deviation(const Network<double>& net, const Vec<double>& theta,
                             const std::vector<PairRows>& in_pairs,
                             const std::vector<PairRows>& out_pairs, std::uint64_t seed) {
  Rng rng(seed);
  const int B = 100;
  const Mat<double> x = random_obs(net.in_dim(), B, rng);
  const Eigen::VectorXi task = random_tasks(B, rng);
  Vec<double> ang(B);
  for (int i = 0; i < B; ++i) ang(i) = rng.uniform(-M_PI, M_PI);
  Mat<double> xr = x, y(net.out_dim(), B), yr(net.out_dim(), B);
  rotate_pairs<double>(xr, in_pairs, ang);
  auto c = net.make_cache();
  net.forward(theta.data(), x, task, *c, y);
  net.forward(theta.data(), xr, task, *c, yr);
  rotate_pairs<double>(y, out_pairs, ang);
  return {(y - yr).cwiseAbs().maxCoeff(), y.cwiseAbs().maxCoeff()};
}

bool is_film_before_grouping(const VariantSpec& v) {
  return v.cond == Conditioning::film_before_grouping;
}

TEST(VariantSymmetry, EquivariantActorsAndCriticsOfEveryEmlpVariant) {
  std::uint64_t seed = 100;
  for (const auto& v : variant_specs()) {
    if (v.backbone != Backbone::emlp) continue;
    SCOPED_TRACE(v.name);
    auto nets = build_networks<double>(v, small_config());
    Rng rng(seed++);
    Vec<double> ta = random_params(*nets.actor, rng, 0.3);
    Vec<double> tc = random_params(*nets.critic, rng, 0.3);
    const auto pairs = observation_pairs(v);
    if (is_film_before_grouping(v)) {
      zero_film(*nets.actor, ta);  // FiLM at its identity initialisation
      zero_film(*nets.critic, tc);
    }
    const Deviation a = symmetry_deviation(*nets.actor, ta, pairs, action_pairs(v), seed++);
    const Deviation c = symmetry_deviation(*nets.critic, tc, pairs, {}, seed++);
    EXPECT_GT(a.scale, 0.1);
    EXPECT_LT(a.max_dev, 1e-9) << "actor";
    EXPECT_LT(c.max_dev, 1e-9) << "critic";
  }
}

TEST(VariantSymmetry, PaperActionsInvariantWithTrainedLookingParameters) {
  // no FiLM-identity shortcut here: all parameters random (IFiLM active)
  for (const char* name : {"emlp-backbone", "emlp-multihead", "emlp-multihead-ifilm"}) {
    SCOPED_TRACE(name);
    const auto& v = variant_spec(name);
    auto nets = build_networks<double>(v, small_config());
    Rng rng(7);
    const Vec<double> ta = random_params(*nets.actor, rng, 0.5);
    const Deviation d = symmetry_deviation(*nets.actor, ta, observation_pairs(v), {}, 8);
    EXPECT_LT(d.max_dev, 1e-5);
    EXPECT_GT(d.scale, 0.1);
  }
}

TEST(VariantSymmetry, VectorActionEquivariantInOmegaXY) {
  const auto& v = variant_spec("emlp-vec-multihead-ifilm");
  auto nets = build_networks<double>(v, small_config());
  Rng rng(9);
  const Vec<double> ta = random_params(*nets.actor, rng, 0.5);
  const auto pairs = observation_pairs(v);
  const Deviation eq = symmetry_deviation(*nets.actor, ta, pairs, action_pairs(v), 10);
  EXPECT_LT(eq.max_dev, 1e-5);
  // and ω_x, ω_y really rotate (an invariant readout would fail this)
  const Deviation inv = symmetry_deviation(*nets.actor, ta, pairs, {}, 10);
  EXPECT_GT(inv.max_dev, 1e-2);
}

TEST(VariantSymmetry, FilmBeforeGroupingMeasurablyBreaksSymmetry) {
  int checked = 0;
  for (const auto& v : variant_specs()) {
    if (!is_film_before_grouping(v)) continue;
    SCOPED_TRACE(v.name);
    auto nets = build_networks<double>(v, small_config());
    Rng rng(11);
    const Vec<double> ta = random_params(*nets.actor, rng, 0.3);  // FiLM away from identity
    const Deviation d = symmetry_deviation(*nets.actor, ta, observation_pairs(v), action_pairs(v), 12);
    EXPECT_GT(d.max_dev, 1e-2 * d.scale) << "max deviation " << d.max_dev << " of scale " << d.scale;
    ++checked;
  }
  EXPECT_EQ(checked, 3);  // emlp-film, emlp-multihead-film, emlp-vec-multihead-film
}

TEST(VariantSymmetry, EveryEmlpOutputSeesPRelXY) {
  for (const auto& v : variant_specs()) {
    if (v.backbone != Backbone::emlp) continue;
    SCOPED_TRACE(v.name);
    auto nets = build_networks<double>(v, small_config());
    Rng rng(13);
    const Vec<double> ta = random_params(*nets.actor, rng, 0.3);
    const Vec<double> tc = random_params(*nets.critic, rng, 0.3);
    for (const Network<double>* net : {nets.actor.get(), nets.critic.get()}) {
      const Vec<double>& th = net == nets.actor.get() ? ta : tc;
      const int B = 100;
      const Mat<double> x = random_obs(net->in_dim(), B, rng);
      Mat<double> x2 = x;
      for (int j = 0; j < B; ++j) {  // a new p_rel x-y, everything else equal
        x2(obs::kPRel, j) = rng.normal();
        x2(obs::kPRel + 1, j) = rng.normal();
      }
      const Eigen::VectorXi task = random_tasks(B, rng);
      Mat<double> y(net->out_dim(), B), y2(net->out_dim(), B);
      auto c = net->make_cache();
      net->forward(th.data(), x, task, *c, y);
      net->forward(th.data(), x2, task, *c, y2);
      EXPECT_GT((y - y2).cwiseAbs().mean(), 1e-3);
    }
  }
}

// The pairing the networks assume (observation_pairs) against physics: yaw the drone's
// body by −θ about its own z axis, with the world position, velocity, angular velocity
// and the hover reference unchanged, build the observation through the task code
// (TaskTracker reference, relative_state, write_actor_obs), and the result must be the
// paired rows rotated by θ and every other row unchanged. Not taken from production code:
// a wrong pair (say p_rel y with z) fails here.
TEST(VariantSymmetry, ObservationPairsAreTheBodyYawOfAPhysicalState) {
  Rng rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    physics::QuadState s;
    s.p_w = Eigen::Vector3d(rng.normal(), rng.normal(), 3 + rng.normal());
    s.v_w = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    s.q_wb = Eigen::Quaterniond(Eigen::Vector4d(rng.normal(), rng.normal(), rng.normal(), rng.normal())).normalized();
    s.omega_b = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    harness::TaskGeometry geo{Eigen::Vector3d(0.5, -1, 3), 0.3};
    harness::TaskTracker t;
    t.begin(harness::Command{harness::Task::hover, 0}, geo, harness::TaskParams{}, s);
    const double theta = rng.uniform(-3.1, 3.1);
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    physics::QuadState r = s;
    r.q_wb = s.q_wb * Eigen::Quaterniond(Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitZ()));
    r.omega_b = Rz * s.omega_b;  // the same physical rotation, in the yawed body frame
    const Eigen::Vector4d prev(0.1, -0.2, 0.3, 0.4);
    Eigen::VectorXf o(obs::kActorDim), o_r(obs::kActorDim);
    harness::write_actor_obs(harness::relative_state(s, t.reference(s)), prev, harness::Task::hover, 0, o.data());
    harness::write_actor_obs(harness::relative_state(r, t.reference(r)), prev, harness::Task::hover, 0, o_r.data());
    const auto pairs = observation_pairs(variant_spec("emlp-multihead-film"));
    Mat<float> want = o;
    rotate_pairs<float>(want, pairs, Vec<float>::Constant(1, static_cast<float>(theta)));
    for (int i = 0; i < obs::kActorDim; ++i) EXPECT_NEAR(o_r(i), want(i, 0), 2e-5) << "row " << i << " trial " << trial;
  }
}

}  // namespace
}  // namespace gear::policies
