// Tests of policies/train_config(.cpp, _json.cpp): JSON round trip of every field, the
// strict loader's messages (file + key path), validation, curriculum schedule, --tasks,
// and that the shipped configs load.
#include "policies/train_config.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>

namespace gear::policies {
namespace {

std::string error_of(const std::string& text) {
  try {
    train_config_from_json_text(text, "cfg.json");
  } catch (const TrainConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TrainConfig, RoundTripsEveryField) {
  TrainConfig c;
  c.seed = 123456789012345ull;
  c.threads = 3;
  c.total_steps = 987654321;
  c.log_every = 3;
  c.checkpoint_every = 9;
  c.ppo.n_envs = 96;
  c.ppo.rollout_steps = 8;
  c.ppo.epochs = 3;
  c.ppo.minibatches = 6;
  c.ppo.gamma = {0.9, 0.91, 0.92, 0.93};
  c.ppo.lambda = 0.9;
  c.ppo.loss.clip = 0.3;
  c.ppo.loss.value_clip = 0.0;
  c.ppo.loss.value_coef = 0.7;
  c.ppo.loss.entropy_coef = 0.002;
  c.ppo.loss.bounds_coef = 0.01;
  c.ppo.loss.bound = 1.2;
  c.ppo.max_grad_norm = 0.5;
  c.ppo.normalize_value = false;
  c.ppo.reward_scale = 0.1;
  c.ppo.termination_penalty = 25.0;
  c.ppo.termination_penalty_ramp = 0.4;
  c.ppo.min_action_std = {0.08, 0.4};
  c.lr.schedule = LrSchedule::linear;
  c.lr.initial = 1e-3;
  c.lr.min = 1e-5;
  c.lr.max = 2e-3;
  c.lr.kl_target = 0.01;
  c.lr.factor = 1.2;
  c.curriculum = {0.1, 0.9, 0.3};
  c.guide = {7.0, 1.5, {1.0, 0.25, 2.0, 3.0}};
  c.tasks.weight = {1, 2, 3, 4};
  c.tasks.cmd[1] = {3, 7};
  c.tasks.dr.mass = 0.05;
  c.tasks.noise.p_m = 0.03;
  c.tasks.start.tilt_rad = 0.4;
  c.tasks.task_params.flip_radius_m = 0.7;
  c.preset = "crazyflie";
  c.agent.hidden = 32;
  c.agent.layers = 3;
  c.agent.film_hidden = 16;
  c.agent.init_log_std = -1.0;
  c.agent.mirror = true;
  const std::string text = train_config_to_json_text(c);
  const TrainConfig back = train_config_from_json_text(text, "x.json");
  EXPECT_EQ(train_config_to_json_text(back), text);
  EXPECT_EQ(back.seed, c.seed);
  EXPECT_EQ(back.ppo.gamma[3], 0.93);
  EXPECT_EQ(back.lr.schedule, LrSchedule::linear);
  EXPECT_EQ(back.tasks.nominal.name, "crazyflie");
  EXPECT_EQ(back.tasks.cmd[1].hi, 7.0);
  EXPECT_EQ(back.ppo.termination_penalty, 25.0);
  EXPECT_EQ(back.ppo.termination_penalty_ramp, 0.4);
  EXPECT_EQ(back.ppo.min_action_std.thrust, 0.08);
  EXPECT_EQ(back.ppo.min_action_std.rates, 0.4);
  EXPECT_EQ(back.guide.coef, 7.0);
  EXPECT_EQ(back.guide.tasks[1], 0.25);
  EXPECT_TRUE(back.agent.mirror);
}

TEST(TrainConfig, MissingKeysKeepDefaults) {
  const TrainConfig c = train_config_from_json_text(R"({"ppo": {"gamma": 0.97}})", "cfg.json");
  const TrainConfig d;
  for (double g : c.ppo.gamma) EXPECT_EQ(g, 0.97);
  EXPECT_EQ(c.ppo.n_envs, d.ppo.n_envs);
  EXPECT_EQ(c.lr.initial, d.lr.initial);
}

TEST(TrainConfig, StrictLoaderNamesFileAndKey) {
  EXPECT_NE(error_of(R"({"ppo": {"epochz": 3}})").find("cfg.json: ppo.epochz: unknown key"),
            std::string::npos)
      << error_of(R"({"ppo": {"epochz": 3}})");
  EXPECT_NE(error_of(R"({"bogus": 1})").find("cfg.json: bogus: unknown key"), std::string::npos);
  EXPECT_NE(error_of(R"({"agent": {"hidden": 1}})").find("cfg.json: agent.hidden: must be >= 4, got 1"),
            std::string::npos)
      << error_of(R"({"agent": {"hidden": 1}})");
  EXPECT_NE(error_of(R"({"ppo": {"lambda": 1e400}})").find("cfg.json:"), std::string::npos)
      << error_of(R"({"ppo": {"lambda": 1e400}})");
  EXPECT_NE(error_of(R"({"ppo": {"epochs": 2.5}})").find("ppo.epochs: must be an integer"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"ppo": {"lambda": 1.5}})").find("ppo.lambda: value 1.5 outside [0, 1]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"ppo": {"gamma": {"hover": 0.9, "hoover": 0.9}}})")
                .find("ppo.gamma.hoover: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"lr": {"schedule": "cosine"}})").find("lr.schedule: \"cosine\" is not one of"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"tasks": {"commands": {"flip": [6, 4]}}})").find("tasks.commands.flip: lo 6 > hi 4"),
            std::string::npos);
  // nets an agent file can hold (policies/agent.h), samples the buffers can hold, drones
  // that can fly at the widest randomisation
  EXPECT_NE(error_of(R"({"agent": {"hidden": 4097}})").find("agent.hidden: value 4097 outside [1, 4096]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"agent": {"layers": 17}})").find("agent.layers"), std::string::npos);
  EXPECT_NE(error_of(R"({"agent": {"film_hidden": 65536}})").find("agent.film_hidden"), std::string::npos);
  EXPECT_NE(error_of(R"({"ppo": {"n_envs": 1048576, "rollout_steps": 100000}})")
                .find("ppo.n_envs: n_envs × rollout_steps = 104857600000 samples per iteration, above 4194304"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"tasks": {"randomization": {"mass": 0.7, "motor_f_max": 0.7}}})")
                .find("cfg.json: tasks.randomization: the weakest drone drawn (mass +70 %, motor_f_max -70 %)"),
            std::string::npos);
  // the scalar limits of scenarios (harness::scalar_limits): no flip rate <= 0, no hover command
  EXPECT_NE(error_of(R"({"tasks": {"commands": {"flip": [-100, -50]}}})")
                .find("tasks.commands.flip[0]: value -100 outside [0.1, 20]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"tasks": {"commands": {"flip": [0, 6]}}})").find("tasks.commands.flip[0]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"tasks": {"commands": {"hover": [0, 2.5]}}})")
                .find("tasks.commands.hover[1]: value 2.5 outside [0, 0]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"tasks": {"commands": {"rotate": [-4, 40]}}})").find("tasks.commands.rotate[1]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"tasks": {"preset": "jumbo"}})").find("tasks.preset"), std::string::npos);
  EXPECT_NE(error_of(R"({"ppo": {"n_envs": 10, "rollout_steps": 3, "minibatches": 4}})")
                .find("ppo.minibatches: 4 does not divide"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"tasks": {"weights": 0}})").find("tasks.weights: all zero"), std::string::npos);
  EXPECT_NE(error_of("{not json").find("cfg.json: not valid JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"agent": {"hidden": "big"}})").find("agent.hidden: must be an integer"),
            std::string::npos);
  try {
    load_train_config("/nonexistent/dir/x.json");
    FAIL() << "no throw";
  } catch (const TrainConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.json"), std::string::npos);
  }
}

TEST(TrainConfig, CurriculumWidensWithProgress) {
  CurriculumConfig c{0.2, 1.0, 0.5};
  EXPECT_DOUBLE_EQ(curriculum_level(c, 0.0), 0.2);
  EXPECT_DOUBLE_EQ(curriculum_level(c, 0.25), 0.6);
  EXPECT_DOUBLE_EQ(curriculum_level(c, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(curriculum_level(c, 0.9), 1.0);
  c.ramp_fraction = 0.0;
  EXPECT_DOUBLE_EQ(curriculum_level(c, 0.0), 1.0);
}

TEST(TrainConfig, ActionStdFloorIsOneNumberOrThrustAndRates) {
  const auto read = [](const std::string& text) { return train_config_from_json_text(text, "x.json"); };
  EXPECT_FALSE(TrainConfig().ppo.min_action_std.on());  // off by default
  const TrainConfig one = read(R"({"ppo": {"min_action_std": 0.5}})");
  EXPECT_EQ(one.ppo.min_action_std.thrust, 0.5);
  EXPECT_EQ(one.ppo.min_action_std.rates, 0.5);
  EXPECT_EQ(read(train_config_to_json_text(one)).ppo.min_action_std.thrust, 0.5);
  // off: not written at all (runs without it render as before the option existed)
  EXPECT_EQ(train_config_to_json_text(TrainConfig()).find("min_action_std"), std::string::npos);
  const TrainConfig two = read(R"({"ppo": {"min_action_std": {"rates": 0.5}}})");
  EXPECT_EQ(two.ppo.min_action_std.thrust, 0.0);
  EXPECT_EQ(two.ppo.min_action_std.rates, 0.5);
  EXPECT_TRUE(two.ppo.min_action_std.on());
  EXPECT_NE(error_of(R"({"ppo": {"min_action_std": {"thrust": 0.3, "rate": 0.5}}})")
                .find("cfg.json: ppo.min_action_std.rate: unknown key"),
            std::string::npos);
  // an earlier build's rendering of the same config ("min_action_std": 0, or a number where
  // this build writes the object) is the same config as this build writes it
  const std::string off = train_config_to_json_text(TrainConfig());
  nlohmann::json old = nlohmann::json::parse(off);
  old["ppo"]["min_action_std"] = 0;
  EXPECT_EQ(canonical_train_config_text(old.dump(), "old.json"), off);
  old["ppo"]["min_action_std"] = 0.5;
  EXPECT_EQ(canonical_train_config_text(old.dump(), "old.json"), train_config_to_json_text(one));
  EXPECT_NE(error_of(R"({"ppo": {"min_action_std": -0.1}})").find("ppo.min_action_std: value -0.1 outside [0, 2]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"ppo": {"min_action_std": [0.3, 0.5]}})")
                .find("cfg.json: ppo.min_action_std: must be a number or {\"thrust\": f, \"rates\": r}, got [0.3,0.5]"),
            std::string::npos);
}

TEST(TrainConfig, TerminationPenaltyRamp) {
  PpoConfig p;
  EXPECT_DOUBLE_EQ(termination_penalty(p, 0.3), 0.0);  // paper default: none
  p.termination_penalty = 50;
  EXPECT_DOUBLE_EQ(termination_penalty(p, 0.0), 50.0);  // no ramp: full from the start
  p.termination_penalty_ramp = 0.5;
  EXPECT_DOUBLE_EQ(termination_penalty(p, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(termination_penalty(p, 0.25), 25.0);
  EXPECT_DOUBLE_EQ(termination_penalty(p, 0.5), 50.0);
  EXPECT_DOUBLE_EQ(termination_penalty(p, 0.8), 50.0);
  EXPECT_NE(error_of(R"({"ppo": {"termination_penalty": -1}})").find("ppo.termination_penalty"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"ppo": {"termination_penalty_ramp": 1.5}})")
                .find("ppo.termination_penalty_ramp: value 1.5 outside [0, 1]"),
            std::string::npos);
}

TEST(TrainConfig, GuideSchedule) {
  GuideConfig g;
  EXPECT_DOUBLE_EQ(guide_coef(g, 0.0), 0.0);  // off by default
  g.coef = 10;
  g.until = 0.5;
  EXPECT_DOUBLE_EQ(guide_coef(g, 0.0), 10.0);
  EXPECT_DOUBLE_EQ(guide_coef(g, 0.25), 5.0);
  EXPECT_DOUBLE_EQ(guide_coef(g, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(guide_coef(g, 0.9), 0.0);
  g.until = 2.0;  // still half on at the end
  EXPECT_DOUBLE_EQ(guide_coef(g, 1.0), 5.0);
  EXPECT_NE(error_of(R"({"guide": {"coef": -1}})").find("guide.coef"), std::string::npos);
  EXPECT_NE(error_of(R"({"guide": {"until": 0}})").find("guide.until"), std::string::npos);
  EXPECT_NE(error_of(R"({"guide": {"tasks": {"flip": -1}}})").find("guide.tasks.flip"), std::string::npos);
  EXPECT_NE(error_of(R"({"guide": {"tasks": {"loop": 1}}})").find("loop"), std::string::npos);
}

TEST(TrainConfig, TaskRestriction) {
  TrainConfig c;
  restrict_tasks(c, parse_task_list("hover,roll"));
  EXPECT_EQ(c.tasks.weight[0], 1.0);
  EXPECT_EQ(c.tasks.weight[1], 0.0);
  EXPECT_EQ(c.tasks.weight[2], 1.0);
  EXPECT_EQ(c.tasks.weight[3], 0.0);
  EXPECT_THROW(parse_task_list("hover,loop"), TrainConfigError);
  EXPECT_THROW(parse_task_list(""), TrainConfigError);
  EXPECT_THROW(parse_task_list("hover,"), TrainConfigError);  // a trailing comma is an empty name
  EXPECT_THROW(parse_task_list(",hover"), TrainConfigError);
  EXPECT_THROW(parse_task_list("hover,,roll"), TrainConfigError);
  TrainConfig d;
  d.tasks.weight = {0, 1, 1, 1};
  EXPECT_THROW(restrict_tasks(d, {harness::Task::hover}), TrainConfigError);
}

TEST(TrainConfig, ShippedConfigsLoad) {
  for (const char* name : {"gear.json", "hover_smoke.json"}) {
    const std::string path = std::string(GEAR_SOURCE_DIR) + "/policies/configs/" + name;
    EXPECT_NO_THROW(load_train_config(path)) << path;
  }
}

}  // namespace
}  // namespace gear::policies
