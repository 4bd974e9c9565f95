// Tests of harness/scenario_json.cpp: the shipped scenarios load; each class of bad input
// (invalid JSON, unknown key, missing key, wrong type, out of range, inconsistent values)
// throws ScenarioError naming the file, the key, the value and what was expected.
#include <gtest/gtest.h>

#include <fstream>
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
  j["physics"]["randomization"]["mass"] = 0.7;
  expect_all(error_of(j), {"bad.json", "key 'physics.randomization.mass' = 0.7", "[0, 0.5]"});
  j = shipped("scenarios/smoke/hover.json");
  j["physics"]["randomization_level"] = 1.5;
  expect_all(error_of(j), {"key 'physics.randomization_level' = 1.5", "[0, 1]"});
  j = shipped("scenarios/smoke/hover.json");
  j["task_params"]["horizon_s"] = 0;
  expect_all(error_of(j), {"key 'task_params.horizon_s' = 0", "(0, 60]"});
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

}  // namespace
}  // namespace gear::harness
