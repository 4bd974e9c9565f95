// Tests of harness/sequence_json.cpp: a valid document parses to the expected model, the
// shipped sequences load, and every class of bad input names file, step index and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "harness/sequence.h"

namespace gear::harness {
namespace {

using nlohmann::json;
const std::string kFile = "scenarios/sequences/test.json";

json valid() {
  return json::parse(R"({
    "name": "t", "seed": 3, "hold_last_s": 2.0,
    "start": {"position": [0, 0, 2], "yaw": 0.5},
    "randomize": {"position_m": 0.05},
    "steps": [
      {"task": "roll", "scalar": 1},
      {"task": "flip", "scalar": 5, "trigger": {"at_time": 0.1}},
      {"task": "rotate", "scalar": 3, "centre": [1, 0, 2],
       "trigger": {"at_time": 0.6, "since": "previous"}},
      {"name": "land", "task": "hover", "target": [0, 0, 2.5], "yaw": "current",
       "trigger": {"at_time": 2.0, "since": "start"}, "timeout_s": 3},
      {"task": "flip", "scalar": 4, "start": [0, 0, 3], "plane_yaw": 1.0,
       "trigger": "manual"},
      {"task": "hover", "target": [0, 0, 3], "trigger": "after_previous"}
    ]})");
}

// the message of the SequenceError thrown by parsing j
std::string error_of(const json& j) {
  try {
    parse_sequence(j.dump(), kFile);
  } catch (const SequenceError& e) {
    return e.what();
  }
  return "(no error)";
}

void expect_error(const json& j, const std::string& key, const std::string& what = "") {
  const std::string msg = error_of(j);
  EXPECT_EQ(msg.rfind(kFile + ": " + key, 0), 0u) << "message: " << msg;
  if (!what.empty()) {
    EXPECT_NE(msg.find(what), std::string::npos) << "message: " << msg;
  }
}

TEST(SequenceJson, ValidDocumentParses) {
  const Sequence s = parse_sequence(valid().dump(), kFile);
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.seed, 3u);
  EXPECT_DOUBLE_EQ(s.start.yaw_rad, 0.5);
  EXPECT_DOUBLE_EQ(s.randomize.position_m, 0.05);
  EXPECT_DOUBLE_EQ(s.randomize.tilt_rad, SequenceRandomization{}.tilt_rad);
  ASSERT_EQ(s.steps.size(), 6u);
  EXPECT_EQ(s.steps[0].trigger.kind, TriggerKind::start);
  EXPECT_TRUE(s.steps[0].anchor_from_state);
  EXPECT_EQ(s.steps[1].trigger.kind, TriggerKind::at_time);
  EXPECT_EQ(s.steps[1].trigger.since, TimeBase::previous);  // the default base
  EXPECT_DOUBLE_EQ(s.steps[1].trigger.at_s, 0.1);
  EXPECT_EQ(s.steps[2].cmd.task, Task::rotate);
  EXPECT_EQ(s.steps[2].geometry.anchor_w, Eigen::Vector3d(1, 0, 2));
  EXPECT_EQ(s.steps[3].name, "land");
  EXPECT_TRUE(s.steps[3].psi_from_state);
  EXPECT_EQ(s.steps[3].trigger.since, TimeBase::start);
  EXPECT_DOUBLE_EQ(step_timeout_s(s.steps[3], s.task_params), 3.0);
  EXPECT_DOUBLE_EQ(step_timeout_s(s.steps[1], s.task_params), 2.5);  // flip horizon
  EXPECT_FALSE(s.steps[4].anchor_from_state);
  EXPECT_FALSE(s.steps[4].psi_from_state);
  EXPECT_DOUBLE_EQ(s.steps[4].geometry.psi_w, 1.0);
  EXPECT_EQ(s.steps[4].trigger.kind, TriggerKind::manual);
  EXPECT_EQ(s.steps[5].trigger.kind, TriggerKind::after_previous);
}

TEST(SequenceJson, ShippedSequencesLoad) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator("scenarios/sequences")) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    const Sequence s = load_sequence(e.path().string());
    EXPECT_FALSE(s.steps.empty());
    EXPECT_EQ(s.sha256.size(), 64u);
    ++n;
  }
  EXPECT_GE(n, 4);
}

TEST(SequenceJson, ErrorsNameFileStepAndKey) {
  {
    // every step to its timeout, then the hold: at most an hour of flight (kept in memory)
    json j = valid();
    const json long_hover = {{"task", "hover"}, {"target", {0, 0, 3}}, {"trigger", "after_previous"}, {"timeout_s", 600}};
    for (int i = 0; i < 5; ++i) j["steps"].push_back(long_hover);
    EXPECT_EQ(error_of(j), "(no error)");  // 3000 s and the six short steps
    j["steps"].push_back(long_hover);
    expect_error(j, "steps", "(every step to its timeout_s, then hold_last_s), above 3600 s");
  }
  {
    json j = valid();
    j["steps"][2]["radius"] = 1.0;
    expect_error(j, "steps[2].radius", "unknown key");
  }
  {
    json j = valid();
    j["steps"][1].erase("scalar");
    expect_error(j, "steps[1].scalar", "missing key");
  }
  {
    json j = valid();
    j["steps"][1]["scalar"] = -5;
    expect_error(j, "steps[1].scalar", "(0, 20]");
  }
  {
    json j = valid();
    j["steps"][1]["trigger"] = "soon";
    expect_error(j, "steps[1].trigger", "after_previous");
  }
  {
    json j = valid();
    j["steps"][2]["trigger"]["at_time"] = -1;
    expect_error(j, "steps[2].trigger.at_time", "[0, 600]");
  }
  {
    json j = valid();
    j["steps"][2]["trigger"]["since"] = "now";
    expect_error(j, "steps[2].trigger.since", "previous");
  }
  {
    json j = valid();
    j["steps"][2]["trigger"]["every"] = 1;
    expect_error(j, "steps[2].trigger.every", "unknown key");
  }
  {
    json j = valid();
    j["steps"][0]["trigger"] = "after_previous";
    expect_error(j, "steps[0].trigger", "first step");
  }
  {
    json j = valid();
    j["steps"][3].erase("trigger");
    expect_error(j, "steps[3].trigger", "missing key");
  }
  {
    json j = valid();
    j["steps"][3]["scalar"] = 1;
    expect_error(j, "steps[3].scalar", "unknown key");  // hover takes no scalar
  }
  {
    json j = valid();
    j["steps"][3]["target"] = {0, 0, 0.5};
    expect_error(j, "steps[3].target[2]", "altitude");
  }
  {
    json j = valid();
    j["steps"][2].erase("centre");
    expect_error(j, "steps[2].centre", "missing key");
  }
  {
    json j = valid();
    j["steps"][4]["task"] = "spin";
    expect_error(j, "steps[4].task", "hover, flip, roll, rotate");
  }
  {
    json j = valid();
    j["steps"][3]["trigger"] = "after_previous";  // follows the rotate
    expect_error(j, "steps[3].trigger", "rotate");
  }
  {
    json j = valid();
    j["steps"][2]["trigger"]["at_time"] = 3.0;  // the flip times out after 2.5 s
    expect_error(j, "steps[2].trigger.at_time", "timeout_s");
  }
  {
    json j = valid();
    j["steps"][4]["timeout_s"] = 0;
    expect_error(j, "steps[4].timeout_s", "(0, 600]");
  }
  {
    json j = valid();
    j["start"]["position"] = {0, 0, 1.0};
    expect_error(j, "start.position[2]", "altitude");
  }
  {
    json j = valid();
    j["randomize"]["tilt"] = 0.1;
    expect_error(j, "randomize.tilt", "unknown key");
  }
  {
    json j = valid();
    j.erase("hold_last_s");
    expect_error(j, "hold_last_s", "missing key");
  }
  {
    json j = valid();
    j["steps"] = json::array();
    expect_error(j, "steps", "non-empty");
  }
  EXPECT_EQ(error_of(valid()), "(no error)");
  try {
    parse_sequence("{\"name\": ", kFile);
    FAIL();
  } catch (const SequenceError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(kFile + ": not valid JSON", 0), 0u) << e.what();
  }
  EXPECT_THROW(load_sequence("scenarios/sequences/does_not_exist.json"), SequenceError);
}

}  // namespace
}  // namespace gear::harness
