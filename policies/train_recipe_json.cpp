// JSON for TrainRecipe (policies/train_recipe.h): a plain training config, or one with a
// `stages` list whose entries override the shared keys. Every stage is read by the strict
// training-config reader, so its messages name the stage ("stages[1].guide.coef").
#include <algorithm>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "harness/json_limits.h"
#include "policies/train_recipe.h"

namespace gear::policies {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& what) {
  throw TrainConfigError(source + ": " + key + ": " + what);
}

// a merge patch's null would silently restore a default: refuse it
void reject_nulls(const json& j, const std::string& path, const std::string& source) {
  if (j.is_null()) fail(source, path, "null is not a value here");
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) reject_nulls(*it, path + "." + it.key(), source);
  }
}

SnapshotSelect select_from_json(const json& j, const std::set<std::string>& stages, const std::string& source) {
  if (!j.is_object()) fail(source, "select", "must be an object with scenarios, episodes, snapshots and stage");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (k != "scenarios" && k != "episodes" && k != "snapshots" && k != "stage")
      fail(source, "select." + k, "unknown key (expected scenarios, episodes, snapshots, stage)");
  }
  for (const char* k : {"scenarios", "episodes", "snapshots", "stage"})
    if (!j.contains(k)) fail(source, std::string("select.") + k, "required");
  SnapshotSelect s;
  s.on = true;
  const json& sc = j["scenarios"];
  if (!sc.is_array() || sc.empty()) fail(source, "select.scenarios", "must be a non-empty list of scenario files");
  for (std::size_t i = 0; i < sc.size(); ++i) {
    if (!sc[i].is_string() || sc[i].get<std::string>().empty())
      fail(source, "select.scenarios[" + std::to_string(i) + "]", "must be a file name, got " + harness::json_excerpt(sc[i]));
    if (std::find(s.scenarios.begin(), s.scenarios.end(), sc[i].get<std::string>()) != s.scenarios.end())
      fail(source, "select.scenarios[" + std::to_string(i) + "]", "lists " + sc[i].get<std::string>() + " twice");
    s.scenarios.push_back(sc[i].get<std::string>());
  }
  const auto positive = [&](const char* k, long long lo, long long hi) {
    const json& v = j[k];
    if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi)
      fail(source, std::string("select.") + k,
           "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + harness::json_excerpt(v));
    return static_cast<int>(v.get<long long>());
  };
  s.episodes = positive("episodes", 1, 1000000);
  s.snapshots = positive("snapshots", 2, 1000);
  if (!j["stage"].is_string() || !stages.count(j["stage"].get<std::string>()))
    fail(source, "select.stage", "must name one of the stages, got " + harness::json_excerpt(j["stage"]));
  s.stage = j["stage"].get<std::string>();
  return s;
}

}  // namespace

TrainRecipe train_recipe_from_json_text(const std::string& text, const std::string& source) {
  json j = harness::parse_json_checked<TrainConfigError>(text, source);
  TrainRecipe r;
  if (j.is_object() && j.contains("select") && !j.contains("stages"))
    fail(source, "select", "chooses among a staged run's snapshots: give a 'stages' list");
  if (!j.is_object() || !j.contains("stages")) {
    r.stages.push_back({"train", train_config_from_json_text(text, source)});
    return r;
  }
  r.staged = true;
  const json stages = j["stages"];
  j.erase("stages");
  const bool has_select = j.contains("select");
  json select;
  if (has_select) {
    select = j["select"];
    j.erase("select");
  }
  if (!stages.is_array()) fail(source, "stages", "must be a list of stage objects, got " + harness::json_excerpt(stages));
  if (stages.empty()) fail(source, "stages", "the list is empty (give at least one stage)");
  if (j.contains("total_steps")) {
    fail(source, "total_steps", "set per stage (stages[i].total_steps) when a stages list is given");
  }
  // the shared keys alone first, so that their faults are named without a stage
  const TrainConfig shared = train_config_from_json_text(j.dump(), source);

  const std::regex name_re("[a-z0-9_-]+");
  std::set<std::string> names;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const std::string at = "stages[" + std::to_string(i) + "]";
    json s = stages[i];
    if (!s.is_object()) fail(source, at, "must be an object with name, total_steps and overrides");
    if (!s.contains("name") || !s["name"].is_string()) fail(source, at + ".name", "required: a string");
    const std::string name = s["name"].get<std::string>();
    if (!std::regex_match(name, name_re)) fail(source, at + ".name", "\"" + name + "\" must match [a-z0-9_-]+");
    if (!names.insert(name).second) fail(source, at + ".name", "\"" + name + "\" names two stages");
    if (!s.contains("total_steps")) fail(source, at + ".total_steps", "required: the stage's env steps");
    if (!s["total_steps"].is_number_integer() || s["total_steps"].get<long long>() <= 0) {
      fail(source, at + ".total_steps", "must be a positive integer, got " + harness::json_excerpt(s["total_steps"]));
    }
    for (const char* key : {"seed", "threads"}) {
      if (s.contains(key)) fail(source, at + "." + key, "set once for the run, at the top level");
    }
    if (s.contains("agent") && s["agent"].is_object()) {
      for (const char* key : {"hidden", "layers", "film_hidden", "init_log_std"}) {
        if (s["agent"].contains(key)) {
          fail(source, at + ".agent." + key, "the network shape is shared by all stages: set it at the top level");
        }
      }
    }
    s.erase("name");
    reject_nulls(s, at, source);
    // over the resolved shared config, so that a per-task object in a stage keeps the
    // shared values of the tasks it does not name
    json merged = json::parse(train_config_to_json_text(shared));
    merged.merge_patch(s);
    TrainStage st{name, train_config_from_json_text(merged.dump(), source, at)};
    st.config.seed = stage_seed(shared.seed, static_cast<int>(i));
    r.stages.push_back(std::move(st));
  }
  if (has_select) r.select = select_from_json(select, names, source);
  return r;
}

TrainRecipe load_train_recipe(const std::string& path) {
  return train_recipe_from_json_text(read_train_config_text(path), path);
}

}  // namespace gear::policies
