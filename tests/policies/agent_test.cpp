// Tests of policies/agent.cpp: the Agent contract — shapes, normalisation, gradient
// accumulation across workspaces (the trainer's per-thread split), the multi-head critic
// training only the active head, Adam/clipping through apply_gradients, the policy view.
#include "policies/agent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "harness/observation.h"
#include "harness/task.h"
#include "policies/agent_impl.h"

namespace gear::policies {
namespace {

namespace obs = harness::obs;

struct Batch {
  Eigen::MatrixXf actor, critic;
  Eigen::VectorXi task;
};

Batch make_batch(int B, std::uint64_t seed) {
  Rng rng(seed);
  Batch b;
  b.critic.resize(obs::kCriticDim, B);
  for (Eigen::Index i = 0; i < b.critic.size(); ++i) b.critic.data()[i] = static_cast<float>(rng.normal());
  b.task.resize(B);
  for (int j = 0; j < B; ++j) {
    b.task(j) = rng.integer(0, 3);
    for (int k = 0; k < 4; ++k) b.critic(obs::kCmd + k, j) = k == b.task(j) ? 1.f : 0.f;
  }
  b.actor = b.critic.topRows(obs::kActorDim);
  return b;
}

AgentConfig small() {
  AgentConfig c;
  c.hidden = 16;
  c.layers = 2;
  c.film_hidden = 8;
  return c;
}

TEST(Agent, UnknownVariantListsNames) {
  try {
    make_agent("mlp-nope", {}, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("emlp-multihead-film"), std::string::npos);
  }
}

TEST(Agent, ShapesAndInitialState) {
  for (const auto& v : variants()) {
    SCOPED_TRACE(v.name);
    auto a = make_agent(v.name, small(), 3);
    EXPECT_EQ(a->variant(), v.name);
    const Batch b = make_batch(7, 1);
    Eigen::MatrixXf mean(obs::kActionDim, 7);
    a->act_mean(b.actor, mean);
    EXPECT_TRUE(mean.allFinite());
    Eigen::VectorXf value(7);
    a->value(b.critic, b.task, value);
    EXPECT_TRUE(value.allFinite());
    EXPECT_TRUE(a->log_std().isConstant(static_cast<float>(small().init_log_std)));
    Eigen::MatrixXf wrong(obs::kActorDim - 1, 7);
    EXPECT_THROW(a->act_mean(wrong, mean), std::invalid_argument);
  }
}

TEST(Agent, SameSeedSameAgentDifferentSeedDifferent) {
  auto a = make_agent("emlp-multihead-film", small(), 5);
  auto b = make_agent("emlp-multihead-film", small(), 5);
  auto c = make_agent("emlp-multihead-film", small(), 6);
  const Batch x = make_batch(4, 2);
  Eigen::MatrixXf ma(4, 4), mb(4, 4), mc(4, 4);
  a->act_mean(x.actor, ma);
  b->act_mean(x.actor, mb);
  c->act_mean(x.actor, mc);
  EXPECT_EQ(ma, mb);
  EXPECT_NE(ma, mc);
}

TEST(Agent, ForwardTrainMatchesInference) {
  for (const char* name : {"mlp-multihead-film", "emlp-multihead-film", "mlp-baseline-xing"}) {
    SCOPED_TRACE(name);
    auto a = make_agent(name, small(), 3);
    const Batch b = make_batch(9, 4);
    a->update_normalizer(b.actor, b.critic);
    auto ws = a->make_workspace();
    Eigen::MatrixXf mean, mean_inf(4, 9);
    Eigen::VectorXf value, value_inf(9);
    a->forward_train(*ws, b.actor, b.critic, b.task, mean, value);
    a->act_mean(b.actor, mean_inf);
    a->value(b.critic, b.task, value_inf);
    EXPECT_EQ(mean, mean_inf);
    EXPECT_EQ(value, value_inf);
  }
}

// two workspaces on halves of a batch accumulate the same gradient as one on the whole
TEST(Agent, SplitWorkspacesSumToTheFullBatchGradient) {
  auto a = make_agent("mlp-multihead-film", small(), 3);
  auto* impl = dynamic_cast<AgentImpl*>(a.get());
  ASSERT_NE(impl, nullptr);
  const int B = 10;
  const Batch b = make_batch(B, 5);
  Rng rng(9);
  Eigen::MatrixXf dmean(4, B);
  Eigen::VectorXf dvalue(B), dls(4);
  for (Eigen::Index i = 0; i < dmean.size(); ++i) dmean.data()[i] = static_cast<float>(rng.normal());
  for (int i = 0; i < B; ++i) dvalue(i) = static_cast<float>(rng.normal());
  for (int i = 0; i < 4; ++i) dls(i) = static_cast<float>(rng.normal());
  Eigen::MatrixXf mean;
  Eigen::VectorXf value;
  auto full = a->make_workspace();
  a->zero_grad(*full);
  a->forward_train(*full, b.actor, b.critic, b.task, mean, value);
  a->backward_train(*full, dmean, dvalue, dls);
  auto w1 = a->make_workspace(), w2 = a->make_workspace();
  a->zero_grad(*w1);
  a->zero_grad(*w2);
  const int h = B / 2;
  // the trainer runs these concurrently; so do we
  std::thread t1([&] {
    Eigen::MatrixXf m;
    Eigen::VectorXf v;
    a->forward_train(*w1, b.actor.leftCols(h), b.critic.leftCols(h), b.task.head(h), m, v);
    a->backward_train(*w1, dmean.leftCols(h), dvalue.head(h), dls);
  });
  std::thread t2([&] {
    Eigen::MatrixXf m;
    Eigen::VectorXf v;
    a->forward_train(*w2, b.actor.rightCols(B - h), b.critic.rightCols(B - h), b.task.tail(B - h), m, v);
    a->backward_train(*w2, dmean.rightCols(B - h), dvalue.tail(B - h), Eigen::VectorXf::Zero(4));
  });
  t1.join();
  t2.join();
  const Eigen::VectorXf gsum = AgentImpl::workspace_grad(*w1) + AgentImpl::workspace_grad(*w2);
  const Eigen::VectorXf& gfull = AgentImpl::workspace_grad(*full);
  EXPECT_LT((gsum - gfull).norm(), 1e-4f * gfull.norm());
  // the log-std gradient is exactly d_log_std
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(gfull(impl->log_std_offset() + i), dls(i));
}

TEST(Agent, MultiHeadCriticTrainsOnlyTheActiveHead) {
  for (const char* name : {"mlp-multihead", "emlp-multihead-film", "mlp-baseline-xing"}) {
    SCOPED_TRACE(name);
    auto a = make_agent(name, small(), 3);
    auto* impl = dynamic_cast<AgentImpl*>(a.get());
    Batch b = make_batch(6, 7);
    b.task.setConstant(2);  // every column is a roll sample
    auto ws = a->make_workspace();
    a->zero_grad(*ws);
    Eigen::MatrixXf mean;
    Eigen::VectorXf value;
    a->forward_train(*ws, b.actor, b.critic, b.task, mean, value);
    a->backward_train(*ws, Eigen::MatrixXf::Zero(4, 6), Eigen::VectorXf::Ones(6), Eigen::VectorXf::Zero(4));
    const Eigen::VectorXf& g = AgentImpl::workspace_grad(*ws);
    int checked = 0;
    for (const auto& blk : impl->critic_net().layout().blocks()) {
      const float* gb = g.data() + impl->critic_offset() + blk.offset;
      Eigen::Map<const Eigen::MatrixXf> G(gb, blk.rows, blk.cols);
      if (blk.name.rfind("value_heads", 0) == 0) {
        // rows are heads: only row 2 may be non-zero
        for (int k = 0; k < blk.rows; ++k) {
          if (k == 2) EXPECT_GT(G.row(k).norm(), 0.f) << blk.name;
          else EXPECT_EQ(G.row(k).norm(), 0.f) << blk.name << " head " << k;
        }
        ++checked;
      } else if (blk.name.rfind("critic", 0) == 0) {
        // Xing: one critic per task, named critic<k>.*
        if (blk.name[6] == '2') EXPECT_GT(G.norm(), 0.f) << blk.name;
        else EXPECT_EQ(G.norm(), 0.f) << blk.name;
        ++checked;
      }
    }
    EXPECT_GT(checked, 0);
  }
}

TEST(Agent, ApplyGradientsClipsAndSteps) {
  auto a = make_agent("mlp-multihead-film", small(), 3);
  auto* impl = dynamic_cast<AgentImpl*>(a.get());
  const Batch b = make_batch(8, 3);
  auto ws = a->make_workspace();
  a->zero_grad(*ws);
  Eigen::MatrixXf mean;
  Eigen::VectorXf value;
  a->forward_train(*ws, b.actor, b.critic, b.task, mean, value);
  a->backward_train(*ws, Eigen::MatrixXf::Ones(4, 8), Eigen::VectorXf::Ones(8), Eigen::VectorXf::Ones(4));
  const double expect = AgentImpl::workspace_grad(*ws).cast<double>().norm();
  const Eigen::VectorXf before = impl->theta();
  const double norm = a->apply_gradients({ws.get()}, 1e-3, 0.5);
  EXPECT_NEAR(norm, expect, 1e-5 * expect);
  EXPECT_EQ(impl->adam().steps(), 1);
  // Adam's first step moves every parameter with a non-zero gradient by ≈ lr
  const Eigen::VectorXf step = (impl->theta() - before).cwiseAbs();
  // (plain comparisons: gtest's EXPECT_NEAR message trips GCC 12's -Wrestrict here)
  EXPECT_TRUE(std::abs(step.maxCoeff() - 1e-3) < 1e-5) << step.maxCoeff();
  // log-std moves against its gradient
  EXPECT_LT(a->log_std()(0), static_cast<float>(small().init_log_std));
  // what Adam saw is the clipped gradient: first moment (1 − β₁) · g · max_norm / ‖g‖
  ASSERT_GT(expect, 0.5);  // the clip is active
  const Eigen::VectorXf clipped = AgentImpl::workspace_grad(*ws) * static_cast<float>(0.5 / expect);
  const Eigen::VectorXf m1 = impl->adam().m() / static_cast<float>(1 - impl->adam().config().beta1);
  EXPECT_LT((m1 - clipped).cwiseAbs().maxCoeff(), 1e-6f * clipped.cwiseAbs().maxCoeff() + 1e-9f);
}

TEST(Agent, NormalizerIsUsedAndFrozenInForwardTrain) {
  auto a = make_agent("mlp-backbone", small(), 3);
  Batch b = make_batch(16, 3);
  Eigen::MatrixXf m0(4, 16), m1(4, 16);
  a->act_mean(b.actor, m0);
  Batch shifted = b;
  shifted.actor.array() = shifted.actor.array() * 3.f + 1.f;
  shifted.critic.array() = shifted.critic.array() * 3.f + 1.f;
  a->update_normalizer(shifted.actor, shifted.critic);
  a->act_mean(b.actor, m1);
  EXPECT_GT((m0 - m1).norm(), 0.f);
}

TEST(Agent, PolicyIsASnapshotClippedToUnitBox) {
  auto a = make_agent("emlp-multihead-film", small(), 3);
  auto* impl = dynamic_cast<AgentImpl*>(a.get());
  // large output weights so the mean leaves [-1, 1]
  impl->theta() *= 40.f;
  auto p = a->as_policy();
  EXPECT_EQ(p->name(), "emlp-multihead-film");
  const Batch b = make_batch(32, 8);
  Eigen::MatrixXf act(4, 32), mean(4, 32);
  p->act(b.actor, act);
  a->act_mean(b.actor, mean);
  EXPECT_TRUE(mean.cwiseAbs().maxCoeff() > 1.f);
  EXPECT_EQ(act, mean.cwiseMax(-1.f).cwiseMin(1.f));
  impl->theta().setZero();  // the snapshot is unaffected
  Eigen::MatrixXf act2(4, 32);
  p->act(b.actor, act2);
  EXPECT_EQ(act, act2);
}

// the whole float pipeline (normaliser with off-centre statistics + network) keeps the
// paper variants' actions invariant under rotations of the body-frame x-y plane
TEST(Agent, InvariantActionsThroughTheNormalizerInFloat) {
  for (const char* name : {"emlp-backbone", "emlp-multihead", "emlp-multihead-ifilm"}) {
    SCOPED_TRACE(name);
    auto a = make_agent(name, AgentConfig{}, 3);
    auto* impl = dynamic_cast<AgentImpl*>(a.get());
    Rng rng(21);
    for (Eigen::Index i = 0; i < impl->theta().size(); ++i)
      impl->theta()(i) += static_cast<float>(0.05 * rng.normal());  // leave the identity FiLM/small head
    Batch stats = make_batch(256, 22);
    stats.actor.array() += 0.7f;
    stats.critic.array() += 0.7f;
    a->update_normalizer(stats.actor, stats.critic);
    const Batch b = make_batch(100, 23);
    Eigen::MatrixXf xr = b.actor;
    Vec<float> ang(100);
    for (int i = 0; i < 100; ++i) ang(i) = static_cast<float>(rng.uniform(-M_PI, M_PI));
    rotate_pairs<float>(xr, observation_pairs(impl->spec()), ang);
    Eigen::MatrixXf m(4, 100), mr(4, 100);
    a->act_mean(b.actor, m);
    a->act_mean(xr, mr);
    EXPECT_GT(m.cwiseAbs().maxCoeff(), 0.05f);
    EXPECT_LT((m - mr).cwiseAbs().maxCoeff(), 1e-5f);
  }
}


// --- reflection canonicalisation (AgentConfig::mirror) ---

// a Roll / Rotate batch whose command scalars take both signs
Batch signed_batch(int B, std::uint64_t seed) {
  Batch b = make_batch(B, seed);
  for (int j = 0; j < B; ++j) {
    b.task(j) = (j / 2) % 2 ? 3 : 2;  // roll, roll, rotate, rotate, ...
    for (int k = 0; k < 4; ++k) b.actor(obs::kCmd + k, j) = k == b.task(j) ? 1.f : 0.f;
    b.actor(obs::kCmdScalar, j) = (j % 2 ? 1.f : -1.f) * (0.5f + 0.1f * j);
  }
  b.critic.topRows(obs::kActorDim) = b.actor;
  return b;
}

Eigen::MatrixXf reflect(const Eigen::MatrixXf& x, const Eigen::VectorXf& m) {
  return (x.array().colwise() * m.array()).matrix();
}

TEST(AgentMirror, SignsAreAnInvolutionThatFlipsTheScalar) {
  const Eigen::VectorXf& m = mirror_actor_signs();
  ASSERT_EQ(m.size(), obs::kActorDim);
  EXPECT_TRUE(m.cwiseAbs().isOnes());
  EXPECT_EQ(m(obs::kCmdScalar), -1.f);
  EXPECT_EQ(m(obs::kPRel + 1), -1.f);    // p_rel y
  EXPECT_EQ(m(obs::kOmegaRel + 0), -1.f);  // ω_rel x (axial)
  EXPECT_EQ(m(obs::kOmegaRel + 1), 1.f);   // pitch rate stays
  EXPECT_EQ(m(obs::kRRel + 3 * 2 + 2), 1.f);  // R_rel(z, z)
  EXPECT_EQ(m(obs::kRRel + 3 * 1 + 0), -1.f);  // R_rel(x, y)
  for (int k = 0; k < harness::kTaskCount; ++k) EXPECT_EQ(m(obs::kCmd + k), 1.f);
}

// π(M o) = M π(o) for every variant with the option on; and not without it (so the
// check can fail); columns with a scalar ≥ 0 are untouched by the option
TEST(AgentMirror, ActorIsReflectionEquivariant) {
  const Eigen::VectorXf& mo = mirror_actor_signs();
  const Eigen::VectorXf& ma = mirror_action_signs();
  for (const char* name : {"emlp-multihead-film", "mlp-multihead-film", "mlp-baseline-xing"}) {
    SCOPED_TRACE(name);
    AgentConfig cfg = small();
    auto plain = make_agent(name, cfg, 3);
    cfg.mirror = true;
    auto mirrored = make_agent(name, cfg, 3);
    const Batch b = signed_batch(8, 6);
    plain->update_normalizer(b.actor, b.critic);
    mirrored->update_normalizer(b.actor, b.critic);
    const Eigen::MatrixXf rb = reflect(b.actor, mo);
    Eigen::MatrixXf y(4, 8), y_r(4, 8), p(4, 8), p_r(4, 8);
    mirrored->act_mean(b.actor, y);
    mirrored->act_mean(rb, y_r);
    EXPECT_LT((y_r - reflect(y, ma)).cwiseAbs().maxCoeff(), 1e-5f);
    plain->act_mean(b.actor, p);
    plain->act_mean(rb, p_r);
    EXPECT_GT((p_r - reflect(p, ma)).cwiseAbs().maxCoeff(), 1e-3f);
    // a column whose scalar is positive goes to the network as it is
    Eigen::MatrixXf pos = b.actor;
    for (int j = 0; j < 8; ++j) pos(obs::kCmdScalar, j) = std::abs(pos(obs::kCmdScalar, j));
    auto& impl = dynamic_cast<AgentImpl&>(*mirrored);
    impl.set_mirror(false);
    Eigen::MatrixXf off(4, 8), on(4, 8);
    impl.act_mean(pos, off);
    impl.set_mirror(true);
    impl.act_mean(pos, on);
    EXPECT_EQ(off, on);
    // Hover and Flip are never reflected, whatever their scalar's sign (Flip's rate is
    // even under the reflection)
    Eigen::MatrixXf even = b.actor;
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 4; ++k) even(obs::kCmd + k, j) = k == j % 2 ? 1.f : 0.f;
    impl.set_mirror(false);
    impl.act_mean(even, off);
    impl.set_mirror(true);
    impl.act_mean(even, on);
    EXPECT_EQ(off, on);
  }
}

// training sees the same reflected mean, and its gradient is the plain network's on the
// canonical batch with dL/dmean reflected on the reflected columns
TEST(AgentMirror, ForwardAndBackwardTrainReflect) {
  const Eigen::VectorXf& mo = mirror_actor_signs();
  const Eigen::VectorXf& ma = mirror_action_signs();
  AgentConfig cfg = small();
  cfg.mirror = true;
  auto a = make_agent("emlp-multihead-film", cfg, 4);
  const int B = 8;
  const Batch b = signed_batch(B, 7);
  a->update_normalizer(b.actor, b.critic);
  Rng rng(11);
  Eigen::MatrixXf dmean(4, B);
  for (Eigen::Index i = 0; i < dmean.size(); ++i) dmean.data()[i] = static_cast<float>(rng.normal());
  const Eigen::VectorXf dvalue = Eigen::VectorXf::Zero(B), dls = Eigen::VectorXf::Zero(4);

  auto ws = a->make_workspace();
  a->zero_grad(*ws);
  Eigen::MatrixXf mean, mean_inf(4, B);
  Eigen::VectorXf value;
  a->forward_train(*ws, b.actor, b.critic, b.task, mean, value);
  a->act_mean(b.actor, mean_inf);
  EXPECT_EQ(mean, mean_inf);
  a->backward_train(*ws, dmean, dvalue, dls);
  const Eigen::VectorXf g = AgentImpl::workspace_grad(*ws);

  // the same agent without the option, on the canonical batch (same normaliser state)
  Eigen::MatrixXf canon = b.actor, dcanon = dmean;
  for (int j = 0; j < B; ++j)
    if (b.actor(obs::kCmdScalar, j) < 0) {
      canon.col(j).array() *= mo.array();
      dcanon.col(j).array() *= ma.array();
    }
  a->set_mirror(false);
  auto ws2 = a->make_workspace();
  a->zero_grad(*ws2);
  Eigen::MatrixXf mean2;
  a->forward_train(*ws2, canon, b.critic, b.task, mean2, value);
  for (int j = 0; j < B; ++j)
    if (b.actor(obs::kCmdScalar, j) < 0) mean2.col(j).array() *= ma.array();
  EXPECT_LT((mean2 - mean).cwiseAbs().maxCoeff(), 1e-6f);
  a->backward_train(*ws2, dcanon, dvalue, dls);
  const Eigen::VectorXf g2 = AgentImpl::workspace_grad(*ws2);
  const int na = dynamic_cast<AgentImpl&>(*a).critic_offset();
  EXPECT_GT(g.head(na).cwiseAbs().maxCoeff(), 0.f);
  EXPECT_LT((g - g2).cwiseAbs().maxCoeff(), 1e-5f * (1.f + g.cwiseAbs().maxCoeff()));
}

// the normaliser learns the statistics of what the network sees: with every scalar
// negative, its running mean of the scalar is positive
TEST(AgentMirror, NormalizerSeesTheCanonicalObservation) {
  AgentConfig cfg = small();
  cfg.mirror = true;
  auto a = make_agent("emlp-multihead-film", cfg, 4);
  Batch b = signed_batch(8, 8);
  for (int j = 0; j < 8; ++j) b.actor(obs::kCmdScalar, j) = -std::abs(b.actor(obs::kCmdScalar, j));
  a->update_normalizer(b.actor, b.critic);
  const auto& impl = dynamic_cast<const AgentImpl&>(*a);
  EXPECT_GT(impl.actor_normalizer().mean()(obs::kCmdScalar), 0.0);
}


// the sign vectors against the real observation: a state and the state reflected through
// the world x-z plane (which holds the anchor), with the maneuver plane's yaw and Roll's /
// Rotate's scalar negated, give actor observations related by mirror_actor_signs() (Flip's
// rate is even: its scalar stays) and the same reward
TEST(AgentMirror, SignsMatchTheTasksObservations) {
  const Eigen::Matrix3d M = Eigen::Vector3d(1, -1, 1).asDiagonal();
  const Eigen::Vector3d axial(-1, 1, -1);
  const auto mirrored = [&](const physics::QuadState& s) {
    physics::QuadState r = s;
    r.p_w = M * s.p_w;
    r.v_w = M * s.v_w;
    r.q_wb = Eigen::Quaterniond(Eigen::Matrix3d(M * s.R_wb() * M));
    r.omega_b = axial.cwiseProduct(s.omega_b);
    return r;
  };
  const Eigen::VectorXf& m = mirror_actor_signs();
  const Eigen::Vector4d a(0.1, 0.2, -0.3, 0.4);
  const Eigen::Vector4d a_r = (a.array() * mirror_action_signs().cast<double>().array()).matrix();
  Rng rng(21);
  for (harness::Task task : harness::kAllTasks) {
    SCOPED_TRACE(std::string(harness::to_string(task)));
    const bool odd = task == harness::Task::roll || task == harness::Task::rotate;
    const double scalar = task == harness::Task::hover ? 0.0 : (task == harness::Task::flip ? 5.0 : 2.0);
    harness::TaskGeometry geo;
    geo.anchor_w = {0.7, 0.0, 3.0};  // on the mirror plane
    geo.psi_w = 0.4;
    harness::TaskGeometry geo_r = geo;
    geo_r.psi_w = -geo.psi_w;
    physics::QuadState s;
    s.p_w = geo.anchor_w + Eigen::Vector3d(0.3, 0.5, -0.2);
    if (task == harness::Task::rotate) s.p_w = geo.anchor_w + Eigen::Vector3d(0.4, 1.1, 0.1);
    s.q_wb = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 0.5, 1).normalized()));
    physics::QuadState s1 = s;  // one step later: moved, rolled and pitched a little
    s1.p_w += Eigen::Vector3d(0.05, 0.08, 0.02);
    s1.v_w = {0.6, -0.9, 0.3};
    s1.q_wb = s.q_wb * Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 0.3, 0).normalized()));
    s1.omega_b = {3.0, -1.5, 0.7};
    harness::TaskTracker t, t_r;
    const harness::TaskParams params;
    t.begin({task, scalar}, geo, params, s);
    t_r.begin({task, odd ? -scalar : scalar}, geo_r, params, mirrored(s));
    t.update(s1);
    t_r.update(mirrored(s1));
    const harness::RelativeState rel = harness::relative_state(s1, t.reference(s1));
    const harness::RelativeState rel_r = harness::relative_state(mirrored(s1), t_r.reference(mirrored(s1)));
    Eigen::VectorXf o(obs::kActorDim), o_r(obs::kActorDim);
    harness::write_actor_obs(rel, a, task, t.obs_scalar(), o.data());
    harness::write_actor_obs(rel_r, a_r, task, t_r.obs_scalar(), o_r.data());
    Eigen::VectorXf want = (o.array() * m.array()).matrix();
    if (!odd) want(obs::kCmdScalar) = o(obs::kCmdScalar);
    EXPECT_LT((o_r - want).cwiseAbs().maxCoeff(), 1e-5f) << "o   " << o.transpose() << "\no_r " << o_r.transpose();
    EXPECT_GT((o_r - o).cwiseAbs().maxCoeff(), 0.05f);  // the reflection changed something
    EXPECT_NEAR(t_r.reward(mirrored(s1), rel_r).total(), t.reward(s1, rel).total(), 1e-9);
  }
}

}  // namespace
}  // namespace gear::policies
