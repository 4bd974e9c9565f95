// Tests of policies/trainer: a short hover training run whose return rises (the tiny
// policies/configs/hover_smoke.json), determinism for a seed and thread count, a
// different seed giving different rows, and resume from a checkpoint reproducing the
// uninterrupted run's rows exactly (all columns but the timing ones); a damaged checkpoint
// refused naming its key.
#include "policies/trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace gear::policies {
namespace {

const char* kVariant = "mlp-multihead-film";

TrainConfig smoke_config() {
  return load_train_config(std::string(GEAR_SOURCE_DIR) + "/policies/configs/hover_smoke.json");
}

// a yet smaller config for the exactness tests: only the rows matter, not learning
TrainConfig tiny_config() {
  TrainConfig c = smoke_config();
  c.ppo.n_envs = 64;
  c.ppo.rollout_steps = 8;
  c.ppo.minibatches = 2;
  c.ppo.epochs = 2;
  c.total_steps = 64 * 8 * 6;
  c.checkpoint_every = 2;
  return c;
}

std::unique_ptr<Trainer> fresh(const TrainConfig& c) {
  return std::make_unique<Trainer>(c, make_agent(kVariant, c.agent, c.seed));
}

// the row without its timing columns
std::string deterministic(const TrainLogRow& r) {
  const std::vector<std::string> cols = train_log_columns();
  std::stringstream ss(format_train_log_row(r));
  std::string cell, out;
  for (const std::string& name : cols) {
    std::getline(ss, cell, ',');
    if (!is_timing_column(name)) out += name + "=" + cell + " ";
  }
  return out;
}

TEST(Trainer, LogHeaderMatchesRows) {
  const TrainLogRow r;
  const std::string h = train_log_header(), row = format_train_log_row(r);
  EXPECT_EQ(std::count(h.begin(), h.end(), ','), std::count(row.begin(), row.end(), ','));
  EXPECT_EQ(h.rfind("iteration,steps,wall_s,sps,", 0), 0u);
  EXPECT_NE(h.find("hover_return"), std::string::npos);
  EXPECT_NE(h.find("rotate_success"), std::string::npos);
}

TEST(Trainer, HoverSmokeReturnRises) {
  const TrainConfig c = smoke_config();
  auto t = fresh(c);
  while (!t->done()) t->iterate();
  const auto& log = t->log();
  ASSERT_GE(log.size(), 10u);
  // mean per-episode hover return over the first and the last few rows
  auto mean_ret = [&](std::size_t b, std::size_t e) {
    double s = 0, n = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (log[i].episodes[0] > 0) {
        s += log[i].ret[0] * double(log[i].episodes[0]);
        n += double(log[i].episodes[0]);
      }
    }
    return n > 0 ? s / n : 0.0;
  };
  // the first rows hold no finished episode when nothing crashes before the horizon
  std::size_t b = 0;
  while (b < log.size() && log[b].episodes[0] == 0) ++b;
  const std::size_t k = 4;
  ASSERT_LT(b + 2 * k, log.size());
  const double first = mean_ret(b, b + k), last = mean_ret(log.size() - k, log.size());
  std::cout << "hover smoke: " << log.size() << " rows, return " << first << " -> " << last
            << ", sps " << log.back().sps << "\n";
  EXPECT_GT(last, 1.3 * first) << "first " << first << " last " << last;
  for (const auto& r : log) {
    EXPECT_TRUE(std::isfinite(r.policy_loss));
    EXPECT_TRUE(std::isfinite(r.value_loss));
    EXPECT_GT(r.lr, 0.0);
  }
}

TEST(Trainer, GuidancePullsTheActorTowardsTheGeometricController) {
  TrainConfig c = tiny_config();
  c.total_steps = 64 * 8 * 30;
  c.guide.coef = 5.0;
  c.guide.until = 1.0;
  auto t = fresh(c);
  while (!t->done()) t->iterate();
  const auto& log = t->log();
  ASSERT_GE(log.size(), 30u);
  for (const auto& r : log) EXPECT_GT(r.guide_loss, 0.0);
  const double first = (log[0].guide_loss + log[1].guide_loss) / 2;
  const double last = (log[log.size() - 2].guide_loss + log.back().guide_loss) / 2;
  std::cout << "guide loss " << first << " -> " << last << "\n";
  EXPECT_LT(last, 0.5 * first);
  // off (the default): no term at all
  TrainConfig d = tiny_config();
  auto u = fresh(d);
  while (!u->done()) u->iterate();
  for (const auto& r : u->log()) EXPECT_EQ(r.guide_loss, 0.0);
  // on, but with the (only) trained task's factor 0: no term either
  TrainConfig h = c;
  h.guide.tasks[static_cast<int>(harness::Task::hover)] = 0.0;
  auto v = fresh(h);
  for (int i = 0; i < 3; ++i) v->iterate();
  for (const auto& r : v->log()) EXPECT_EQ(r.guide_loss, 0.0);
}

TEST(Trainer, ActionStdFloorHoldsSigmaAgainstTheObjective) {
  // a negative entropy bonus pulls σ down every step; the floor holds it, from the first
  // rollout of a policy that starts below it (a stage that begins under the floor)
  TrainConfig c = tiny_config();
  c.agent.init_log_std = std::log(0.05);
  c.ppo.loss.entropy_coef = -1.0;
  c.total_steps = 64 * 8 * 10;
  TrainConfig off = c;
  c.ppo.min_action_std = {0.1, 0.1};
  auto held = fresh(c), free = fresh(off);
  while (!held->done()) held->iterate();
  while (!free->done()) free->iterate();
  ASSERT_EQ(held->log().size(), free->log().size());
  EXPECT_NEAR(held->log().front().action_std, 0.1, 1e-6);
  EXPECT_NEAR(free->log().front().action_std, 0.05, 1e-6);
  for (const auto& r : held->log()) EXPECT_GE(r.action_std, 0.1 * (1 - 1e-6));
  // without it the same objective takes σ further down
  EXPECT_LT(free->log().back().action_std, 0.95 * free->log().front().action_std);
  const Eigen::VectorXf ls = held->agent().log_std();
  EXPECT_GE(ls.minCoeff(), float(std::log(0.1)) - 1e-6f);
  EXPECT_NEAR(ls.minCoeff(), std::log(0.1), 1e-6) << "the floor binds: the objective pushes below it";
  // the thrust and the body rates apart: each action held at its own floor
  TrainConfig split = c;
  split.ppo.min_action_std = {0.08, 0.2};
  auto two = fresh(split);
  while (!two->done()) two->iterate();
  const Eigen::VectorXf l2 = two->agent().log_std();
  EXPECT_NEAR(l2(0), std::log(0.08), 1e-6);
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(l2(i), std::log(0.2), 1e-6) << "action " << i;
}

TEST(Trainer, SameSeedSameThreadsSameRows) {
  const TrainConfig c = tiny_config();
  auto a = fresh(c), b = fresh(c);
  for (int i = 0; i < 3; ++i) {
    a->iterate();
    b->iterate();
  }
  ASSERT_EQ(a->log().size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(deterministic(a->log()[i]), deterministic(b->log()[i]));

  TrainConfig d = c;
  d.seed = c.seed + 1;
  auto other = fresh(d);
  for (int i = 0; i < 3; ++i) other->iterate();
  EXPECT_NE(deterministic(a->log()[2]), deterministic(other->log()[2]));
}

TEST(Trainer, ResumeGivesTheUninterruptedRows) {
  TrainConfig c = tiny_config();
  c.guide.coef = 2.0;  // guidance on: its loss column must survive the checkpoint too
  c.guide.until = 2.0;
  const std::string dir = std::string(GEAR_BINARY_DIR) + "/trainer_test_ckpt";
  std::filesystem::remove_all(dir);

  auto whole = fresh(c);
  while (!whole->done()) whole->iterate();  // 6 iterations, segments at 0, 2, 4
  ASSERT_GT(whole->log()[0].guide_loss, 0.0);

  auto part = fresh(c);
  part->iterate();
  part->iterate();
  ASSERT_TRUE(part->at_segment_start());
  part->save_checkpoint(dir);
  part->iterate();  // work past the checkpoint that the "interruption" throws away
  part.reset();

  auto resumed = Trainer::resume(c, dir);
  EXPECT_EQ(resumed->iteration(), 2);
  EXPECT_EQ(resumed->log().size(), 2u);
  while (!resumed->done()) resumed->iterate();
  ASSERT_EQ(resumed->log().size(), whole->log().size());
  for (std::size_t i = 0; i < whole->log().size(); ++i) {
    EXPECT_EQ(deterministic(resumed->log()[i]), deterministic(whole->log()[i])) << "row " << i;
  }

  // a different config is refused, naming the field
  TrainConfig other = c;
  other.ppo.epochs = 3;
  try {
    Trainer::resume(other, dir);
    FAIL() << "resume with another config did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ppo.epochs"), std::string::npos) << e.what();
  }

  // a checkpoint written by an earlier build renders the same config otherwise (here a
  // floor that is off written out as "min_action_std": 0): it is the same config and resumes
  {
    const std::string file = dir + "/trainer.json";
    std::ifstream in(file);
    nlohmann::json j = nlohmann::json::parse(in);
    in.close();
    ASSERT_FALSE(j["config"]["ppo"].contains("min_action_std"));
    j["config"]["ppo"]["min_action_std"] = 0;
    std::ofstream(file) << j.dump();
    EXPECT_EQ(Trainer::resume(c, dir)->iteration(), 2);
  }
  std::filesystem::remove_all(dir);
}

// a checkpoint whose counters no run writes (edited, or damaged) is refused before
// training, naming trainer.json and the key; the good one resumes
TEST(Trainer, ResumeRefusesACheckpointNoRunWritesNamingTheKey) {
  using nlohmann::json;
  const TrainConfig c = tiny_config();
  const std::string dir = std::string(GEAR_BINARY_DIR) + "/trainer_test_bad_ckpt";
  std::filesystem::remove_all(dir);
  auto t = fresh(c);
  for (int i = 0; i < 4; ++i) t->iterate();
  t->save_checkpoint(dir);
  const std::string file = dir + "/trainer.json";
  const json good = [&] {
    std::ifstream in(file);
    return json::parse(in);
  }();
  ASSERT_EQ(Trainer::resume(c, dir)->iteration(), 4);
  const auto refused = [&](const std::string& key, const json& value, const std::string& want) {
    json bad = good;
    json* at = &bad;
    std::string rest = key;
    for (std::size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1))
      at = &(*at)[rest.substr(0, dot)];
    if (value.is_null()) at->erase(rest);
    else (*at)[rest] = value;
    std::ofstream(file) << bad.dump();
    try {
      Trainer::resume(c, dir);
      ADD_FAILURE() << key << " = " << value.dump() << " was accepted";
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(file + ": " + want, 0), 0u) << key << ": " << m;
    }
  };
  const std::int64_t per = c.steps_per_iteration();
  refused("steps", -5, "steps: -5 is not iteration 4");
  refused("steps", 3 * per, "steps: ");
  refused("steps", 1e18, "steps: expected an integer, found 1e+18");
  refused("iteration", 2, "steps: ");  // a segment start, but not the steps' iteration
  refused("iteration", 1000000000000000LL, "iteration: 1000000000000000 is outside 0 … 6");
  refused("iteration", 3, "iteration: 3 is not a segment start");
  refused("lr", -1, "lr: must be a finite number >= 0");
  refused("lr", "fast", "lr: expected a number, found \"fast\"");
  refused("wall_s", -1, "wall_s: must be a finite number >= 0");
  refused("curriculum", 5, "curriculum: 5");
  refused("surprise", 1, "surprise: unknown key");
  refused("accum.surprise", 1, "accum.surprise: unknown key");
  refused("accum.kl", "x", "accum.kl: expected a number");
  refused("accum.steps", 7, "accum: ");
  refused("steps", nullptr, "steps: missing");
  json log = good["log"];
  ASSERT_EQ(log.size(), 4u);
  log[2]["steps"] = 27;
  refused("log", log, "log[2]: iteration 3 / steps 27 do not follow");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gear::policies
