// Tests of harness/scenario_json.cpp: the shipped scenarios load; each class of bad input
// (invalid JSON, unknown key, missing key, wrong type, out of range, inconsistent values)
// throws ScenarioError naming the file, the key, the value and what was expected.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "harness/scenario.h"
#include "harness/sha256.h"

namespace gear::harness {
namespace {

using nlohmann::json;

std::string src(const std::string& rel) { return std::string(GEAR_SOURCE_DIR) + "/" + rel; }

json shipped(const std::string& rel) {
  std::ifstream in(src(rel));
  return json::parse(in);
}

// the message of the ScenarioError that parsing j throws (fails the test if none)
std::string error_of(const json& j) {
  try {
    parse_scenario(j.dump(2), "bad.json");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ScenarioError for " << j.dump();
  return "";
}

void expect_all(const std::string& msg, std::initializer_list<const char*> parts) {
  for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg << "\n  lacks: " << p;
}

TEST(ScenarioJson, ShippedScenariosLoad) {
  for (const char* suite : {"paper", "smoke"}) {
    for (const char* t : {"hover", "flip", "roll", "rotate"}) {
      const std::string rel = std::string("scenarios/") + suite + "/" + t + ".json";
      const Scenario sc = load_scenario(src(rel));
      EXPECT_EQ(to_string(sc.task), t);
      EXPECT_EQ(sc.episodes, std::string(suite) == "paper" ? 4096 : 64);
      EXPECT_EQ(sc.sha256, sha256_file(src(rel)));
      EXPECT_EQ(sc.path, src(rel));
    }
  }
  const Scenario roll = load_scenario(src("scenarios/paper/roll.json"));
  EXPECT_EQ(roll.distribution, CommandDistribution::set);
  EXPECT_EQ(roll.cmd_values.size(), 10u);
  EXPECT_TRUE(in_distribution(roll, -3));
  EXPECT_FALSE(in_distribution(roll, 4));
  const Scenario flip = load_scenario(src("scenarios/paper/flip.json"));
  EXPECT_DOUBLE_EQ(flip.cmd.lo, 2);
  EXPECT_DOUBLE_EQ(flip.cmd.hi, 8);
  EXPECT_DOUBLE_EQ(flip.train.lo, 4);
  EXPECT_DOUBLE_EQ(flip.train.hi, 6);
  EXPECT_DOUBLE_EQ(flip.task_params.horizon_s, 2.5);
}

TEST(ScenarioJson, MissingFileAndInvalidJson) {
  try {
    load_scenario("/nonexistent/x.json");
    FAIL();
  } catch (const ScenarioError& e) {
    expect_all(e.what(), {"/nonexistent/x.json", "cannot open"});
  }
  try {
    parse_scenario("{\"name\": ", "broken.json");
    FAIL();
  } catch (const ScenarioError& e) {
    expect_all(e.what(), {"broken.json", "not valid JSON"});
  }
  // a number beyond double: the parser's overflow, still naming the file
  try {
    parse_scenario("{\"episodes\": 1e400}", "huge.json");
    FAIL();
  } catch (const ScenarioError& e) {
    expect_all(e.what(), {"huge.json", "1e400"});
  }
}

TEST(ScenarioJson, UnknownKeys) {
  json j = shipped("scenarios/smoke/hover.json");
  j["episdoes"] = 3;
  expect_all(error_of(j), {"bad.json", "unknown key 'episdoes'", "allowed here:", "episodes"});
  j = shipped("scenarios/smoke/hover.json");
  j["start"]["tilt_deg"] = 3;
  expect_all(error_of(j), {"bad.json", "unknown key 'start.tilt_deg'", "tilt_rad"});
  j = shipped("scenarios/smoke/flip.json");
  j["command"]["values"] = json::array({1, 2});
  expect_all(error_of(j), {"unknown key 'command.values'"});
}

TEST(ScenarioJson, MissingKeys) {
  json j = shipped("scenarios/smoke/hover.json");
  j.erase("seed");
  expect_all(error_of(j), {"bad.json", "missing key 'seed'"});
  j = shipped("scenarios/smoke/roll.json");
  j["task_params"].erase("roll_tol_rad");
  expect_all(error_of(j), {"missing key 'task_params.roll_tol_rad'"});
  j = shipped("scenarios/smoke/hover.json");
  j["physics"]["randomization"].erase("drag");
  expect_all(error_of(j), {"missing key 'physics.randomization.drag'"});
}

TEST(ScenarioJson, NamesAreSafeForReportsAndFileNames) {
  for (const char* bad : {"a|b", "a\nb", "a/b", "a b"}) {
    json j = shipped("scenarios/smoke/hover.json");
    j["name"] = bad;
    expect_all(error_of(j), {"bad.json", "name", "A-Z a-z 0-9 . _ + -"});
  }
  json j = shipped("scenarios/smoke/hover.json");
  j["name"] = "robust-hover_mass_1.25+x";
  EXPECT_NO_THROW(parse_scenario(j.dump(), "ok.json"));
}

TEST(ScenarioJson, WrongTypes) {
  json j = shipped("scenarios/smoke/hover.json");
  j["episodes"] = "many";
  expect_all(error_of(j), {"bad.json", "key 'episodes' = \"many\"", "expected an integer in [1, 10000000]"});
  j = shipped("scenarios/smoke/hover.json");
  j["episodes"] = 2.5;
  expect_all(error_of(j), {"key 'episodes' = 2.5", "integer"});
  j = shipped("scenarios/smoke/hover.json");
  j["observation_noise"]["enabled"] = 1;
  expect_all(error_of(j), {"key 'observation_noise.enabled' = 1", "true or false"});
  j = shipped("scenarios/smoke/hover.json");
  j["start"] = json::array();
  expect_all(error_of(j), {"key 'start' = []", "expected an object"});
  j = shipped("scenarios/smoke/hover.json");
  j["train_range"] = "0..0";
  expect_all(error_of(j), {"key 'train_range' = \"0..0\"", "expected [lo, hi]"});
  j = shipped("scenarios/smoke/hover.json");
  j["seed"] = -1;
  expect_all(error_of(j), {"key 'seed' = -1", "expected an integer in [0, 2^64 - 1]"});
}

TEST(ScenarioJson, OutOfRangeValues) {
  json j = shipped("scenarios/smoke/hover.json");
  j["physics"]["randomization"]["mass"] = 0.95;
  expect_all(error_of(j), {"bad.json", "key 'physics.randomization.mass' = 0.95", "[0, 0.9]"});
  j = shipped("scenarios/smoke/hover.json");
  j["physics"]["randomization_level"] = 3.5;
  expect_all(error_of(j), {"key 'physics.randomization_level' = 3.5", "[0, 3]"});
  j = shipped("scenarios/smoke/hover.json");
  j["physics"]["randomization_level"] = 3;
  j["physics"]["randomization"]["drag"] = 0.4;  // 3 × 0.4 = 1.2: a factor could reach 0
  expect_all(error_of(j), {"key 'physics.randomization.drag' = 0.4", "could reach zero"});
  j = shipped("scenarios/smoke/hover.json");
  j["task_params"]["horizon_s"] = 0;
  expect_all(error_of(j), {"key 'task_params.horizon_s' = 0", "[0.1, 60]"});
  j["task_params"]["horizon_s"] = 1e-9;
  expect_all(error_of(j), {"key 'task_params.horizon_s' = 1e-09", "[0.1, 60]"});
  j = shipped("scenarios/smoke/hover.json");
  j["start"]["altitude_m"] = 1.0;
  expect_all(error_of(j), {"key 'start.altitude_m' = 1.0", "[1.5, 100]"});
  j = shipped("scenarios/smoke/flip.json");
  j["command"]["range"] = json::array({6, 4});
  expect_all(error_of(j), {"key 'command.range' = [6,4]", "lo <= hi"});
  j = shipped("scenarios/smoke/flip.json");
  j["command"]["range"] = json::array({-1, 4});
  expect_all(error_of(j), {"key 'command.range' = [-1,4]", "0.1 <= lo"});
  j = shipped("scenarios/smoke/hover.json");
  j["episodes"] = 0;
  expect_all(error_of(j), {"key 'episodes' = 0", "[1, 10000000]"});
}

TEST(ScenarioJson, InconsistentOrUnknownValues) {
  json j = shipped("scenarios/smoke/hover.json");
  j["task"] = "loop";
  expect_all(error_of(j), {"key 'task' = \"loop\"", "hover, flip, roll, rotate"});
  j = shipped("scenarios/smoke/roll.json");
  j["command"] = {{"distribution", "uniform"}, {"range", {-3, 3}}};
  expect_all(error_of(j), {"key 'command.distribution' = \"uniform\"", "integers"});
  j = shipped("scenarios/smoke/roll.json");
  j["command"]["values"] = json::array({1, 2.5});
  expect_all(error_of(j), {"key 'command.values' = [1,2.5]", "integers"});
  j = shipped("scenarios/smoke/hover.json");
  j["physics"]["preset"] = "big_drone";
  expect_all(error_of(j), {"key 'physics.preset' = \"big_drone\""});
  j = shipped("scenarios/smoke/hover.json");
  j["command"]["distribution"] = "normal";
  expect_all(error_of(j), {"key 'command.distribution' = \"normal\"", "\"uniform\" or \"set\""});
}

// issue: robustness keys (physics.scale, wind, latency) and their bad values
TEST(ScenarioJson, RobustnessKeysLoad) {
  json j = shipped("scenarios/smoke/hover.json");
  j["physics"]["scale"] = {{"mass", 1.25}, {"motor_tau", 2.0}};
  j["wind"] = {{"speed_m_s", json::array({0, 8})},
               {"gusts", {{"model", "dryden"}, {"intensity_m_s", 1.0}, {"length_scale_m", 20}}}};
  j["latency"] = {{"action_ms", 10}, {"observation_ms", json::array({0, 20})}};
  const Scenario sc = parse_scenario(j.dump(), "ok.json");
  EXPECT_DOUBLE_EQ(sc.scale.mass, 1.25);
  EXPECT_DOUBLE_EQ(sc.scale.motor_tau, 2.0);
  EXPECT_DOUBLE_EQ(sc.scale.inertia, 1.0);
  EXPECT_TRUE(sc.wind.enabled);
  EXPECT_EQ(sc.wind.gusts, physics::GustModel::dryden);
  EXPECT_DOUBLE_EQ(sc.wind.speed_m_s.hi, 8);
  EXPECT_DOUBLE_EQ(sc.latency.action_ms.lo, 10);
  EXPECT_DOUBLE_EQ(sc.latency.observation_ms.hi, 20);
  // the drawn episode carries them: heavier drone, delays on the 1 ms grid
  Rng rng(1);
  const EpisodeSpec e = draw_episode(sc, physics::gear_fpv(), rng);
  EXPECT_GT(e.params.dynamics.mass_kg, 1.25 * 0.46 * 0.9 - 1e-9);
  EXPECT_EQ(e.disturbance.action_delay_substeps, 10);
  EXPECT_GE(e.disturbance.observation_delay_substeps, 0);
  EXPECT_LE(e.disturbance.observation_delay_substeps, 20);
  EXPECT_LE(e.disturbance.wind.mean_w.head<2>().norm(), 8 + 1e-9);
  EXPECT_TRUE(e.obs_bias.isZero());
  // a sensor bias: constant per episode, within ±x per axis, drawn after everything else
  j["sensor_bias"] = {{"p_m", 0.05}, {"omega_rad_s", 0.1}};
  const Scenario sb = parse_scenario(j.dump(), "bias.json");
  Rng r2(1);
  const EpisodeSpec eb = draw_episode(sb, physics::gear_fpv(), r2);
  EXPECT_EQ(eb.params.dynamics.mass_kg, e.params.dynamics.mass_kg);
  EXPECT_GT(eb.obs_bias.head<3>().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE(eb.obs_bias.head<3>().cwiseAbs().maxCoeff(), 0.05);
  EXPECT_TRUE(eb.obs_bias.segment<3>(3).isZero());
  EXPECT_LE(eb.obs_bias.tail<3>().cwiseAbs().maxCoeff(), 0.1);
  j["sensor_bias"] = {{"p_m", -0.05}};
  expect_all(error_of(j), {"key 'sensor_bias.p_m' = -0.05", "[0, 2]"});
  j["sensor_bias"] = {{"position", 0.05}};
  expect_all(error_of(j), {"unknown key 'sensor_bias.position'"});
}

// a file without the new keys draws exactly the episodes it drew before they existed
TEST(ScenarioJson, OldFilesDrawUnchangedEpisodes) {
  json j = shipped("scenarios/smoke/hover.json");
  const Scenario a = parse_scenario(j.dump(), "a.json");
  j["physics"]["scale"] = json::object();
  j["latency"] = {{"action_ms", 0}};
  const Scenario b = parse_scenario(j.dump(), "b.json");
  for (int i = 0; i < 5; ++i) {
    Rng ra = Rng::stream(a.seed, i), rb = Rng::stream(b.seed, i);
    const EpisodeSpec ea = draw_episode(a, physics::gear_fpv(), ra);
    const EpisodeSpec eb = draw_episode(b, physics::gear_fpv(), rb);
    EXPECT_EQ(ea.params.dynamics.mass_kg, eb.params.dynamics.mass_kg);
    EXPECT_EQ(ea.start.p_w, eb.start.p_w);
    EXPECT_EQ(ra.next(), rb.next());  // same number of draws
    EXPECT_FALSE(ea.disturbance.wind.active());
  }
}

TEST(ScenarioJson, RobustnessBadValues) {
  auto with = [](const std::function<void(json&)>& edit) {
    json j = shipped("scenarios/smoke/hover.json");
    edit(j);
    return j;
  };
  expect_all(error_of(with([](json& j) { j["physics"]["scale"] = {{"mass", 0}}; })),
             {"bad.json", "key 'physics.scale.mass' = 0", "[0.1, 5]"});
  expect_all(error_of(with([](json& j) { j["physics"]["scale"] = {{"inertia", 1e-100}}; })),
             {"key 'physics.scale.inertia' = 1e-100", "[0.1, 5]"});
  expect_all(error_of(with([](json& j) { j["physics"]["scale"] = {{"drag", -1}}; })),
             {"key 'physics.scale.drag' = -1"});
  expect_all(error_of(with([](json& j) { j["physics"]["scale"] = {{"motor_f_max", 0.25}}; })),
             {"key 'physics.scale'", "thrust-to-weight 1.025", "below 1.2"});
  expect_all(error_of(with([](json& j) { j["physics"]["scale"] = {{"weight", 1}}; })),
             {"unknown key 'physics.scale.weight'"});
  expect_all(error_of(with([](json& j) {
               j["physics"]["randomization_level"] = 3;
               j["physics"]["randomization"]["mass"] = 0.3;
               j["physics"]["randomization"]["motor_f_max"] = 0.25;
             })),
             {"key 'physics.randomization_level'", "weakest drone", "below 1.2"});
  expect_all(error_of(with([](json& j) { j["wind"] = {{"speed_m_s", "fast"}}; })),
             {"key 'wind.speed_m_s' = \"fast\"", "expected a number or [lo, hi]"});
  expect_all(error_of(with([](json& j) { j["wind"] = {{"speed_m_s", json::array({5, 2})}}; })),
             {"key 'wind.speed_m_s' = [5,2]", "lo <= hi"});
  // above the bound (and so any non-finite value)
  expect_all(error_of(with([](json& j) { j["wind"] = {{"speed_m_s", 31}}; })), {"key 'wind.speed_m_s' = 31"});
  expect_all(error_of(with([](json& j) { j["wind"] = {{"gusts", {{"model", "von-karman"}}}}; })),
             {"key 'wind.gusts.model'", "\"ou\" or \"dryden\""});
  expect_all(error_of(with([](json& j) {
               j["wind"] = {{"gusts", {{"model", "ou"}, {"intensity_m_s", 1}}}};
             })),
             {"missing key 'wind.gusts.time_scale_s'"});
  expect_all(error_of(with([](json& j) { j["wind"] = {{"gust", 1}}; })), {"unknown key 'wind.gust'"});
  expect_all(error_of(with([](json& j) { j["latency"] = {{"action_ms", -1}}; })),
             {"key 'latency.action_ms' = -1"});
  expect_all(error_of(with([](json& j) { j["latency"] = {{"observation_ms", 2.5}}; })),
             {"key 'latency.observation_ms' = 2.5", "multiple of the physics step (1 ms)"});
  expect_all(error_of(with([](json& j) { j["latency"] = {{"action", 10}}; })),
             {"unknown key 'latency.action'"});
}

}  // namespace
}  // namespace gear::harness
