// Tests of policies/train_recipe(.cpp, _json.cpp): a plain config is a one-stage recipe; a
// stages list overrides the shared keys per stage; run-level overrides reach every stage;
// every malformed recipe is refused with the file and key path; the shipped recipes load.
#include "policies/train_recipe.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

namespace gear::policies {
namespace {

std::string error_of(const std::string& text) {
  try {
    train_recipe_from_json_text(text, "r.json");
  } catch (const TrainConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TrainRecipe, PlainConfigIsOneStage) {
  const TrainRecipe r = train_recipe_from_json_text(R"({"seed": 4, "total_steps": 1000, "ppo": {"epochs": 3}})", "r");
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_FALSE(r.staged);
  EXPECT_EQ(r.stages[0].config.ppo.epochs, 3);
  EXPECT_EQ(r.stages[0].config.seed, 4u);
  EXPECT_EQ(r.total_steps(), 1000);
}

TEST(TrainRecipe, StagesOverrideTheSharedKeys) {
  const TrainRecipe r = train_recipe_from_json_text(R"({
    "seed": 5, "ppo": {"epochs": 3, "minibatches": 2, "gamma": {"hover": 0.995}},
    "agent": {"hidden": 48},
    "guide": {"coef": 10, "until": 2},
    "stages": [
      {"name": "base", "total_steps": 6000},
      {"name": "finetune", "total_steps": 4000, "ppo": {"gamma": {"hover": 0.998}},
       "agent": {"mirror": true}, "guide": {"coef": 30, "tasks": {"hover": 10}}}]})",
                                                    "r");
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_TRUE(r.staged);
  EXPECT_EQ(r.total_steps(), 10000);
  const TrainConfig &a = r.stages[0].config, &b = r.stages[1].config;
  EXPECT_EQ(r.stages[0].name, "base");
  EXPECT_EQ(a.total_steps, 6000);
  EXPECT_EQ(b.total_steps, 4000);
  // shared keys reach both; objects merge key by key
  EXPECT_EQ(a.ppo.epochs, 3);
  EXPECT_EQ(b.ppo.epochs, 3);
  EXPECT_EQ(b.ppo.minibatches, 2);
  EXPECT_EQ(a.agent.hidden, 48);
  EXPECT_EQ(b.agent.hidden, 48);
  EXPECT_DOUBLE_EQ(a.ppo.gamma[0], 0.995);
  EXPECT_DOUBLE_EQ(b.ppo.gamma[0], 0.998);
  EXPECT_FALSE(a.agent.mirror);
  EXPECT_TRUE(b.agent.mirror);
  EXPECT_DOUBLE_EQ(a.guide.coef, 10);
  EXPECT_DOUBLE_EQ(b.guide.coef, 30);
  EXPECT_DOUBLE_EQ(b.guide.until, 2);  // kept from the shared guide
  EXPECT_DOUBLE_EQ(a.guide.tasks[0], 1);
  EXPECT_DOUBLE_EQ(b.guide.tasks[0], 10);
  // stage 0 trains with the run seed, later stages with streams of it
  EXPECT_EQ(a.seed, 5u);
  EXPECT_EQ(b.seed, stage_seed(5, 1));
  EXPECT_NE(b.seed, 5u);
}

// a stage's partial action-noise floor merges over the shared one (it does not reset the
// group it leaves out)
TEST(TrainRecipe, AStagesPartialActionStdFloorKeepsTheSharedOne) {
  const TrainRecipe r = train_recipe_from_json_text(R"({
    "ppo": {"min_action_std": 0.3},
    "stages": [{"name": "a", "total_steps": 1000},
               {"name": "b", "total_steps": 1000, "ppo": {"min_action_std": {"rates": 0.5}}},
               {"name": "c", "total_steps": 1000, "ppo": {"min_action_std": 0}}]})",
                                                    "r");
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_EQ(r.stages[0].config.ppo.min_action_std.thrust, 0.3);
  EXPECT_EQ(r.stages[0].config.ppo.min_action_std.rates, 0.3);
  EXPECT_EQ(r.stages[1].config.ppo.min_action_std.thrust, 0.3);
  EXPECT_EQ(r.stages[1].config.ppo.min_action_std.rates, 0.5);
  EXPECT_FALSE(r.stages[2].config.ppo.min_action_std.on());
}

TEST(TrainRecipe, StageSeedsDifferAcrossRunsAndStages) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 0; s < 20; ++s)
    for (int i = 0; i < 4; ++i) seen.insert(stage_seed(s, i));
  EXPECT_EQ(seen.size(), 80u);
  EXPECT_EQ(stage_seed(9, 0), 9u);
}

TEST(TrainRecipe, RunLevelOverridesReachEveryStage) {
  TrainRecipe r = train_recipe_from_json_text(
      R"({"stages": [{"name": "a", "total_steps": 100}, {"name": "b", "total_steps": 100}]})", "r");
  set_run_seed(r, 11);
  set_run_threads(r, 1);
  restrict_tasks(r, {harness::Task::hover});
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(r.stages[i].config.seed, stage_seed(11, i));
    EXPECT_EQ(r.stages[i].config.threads, 1);
    EXPECT_EQ(r.stages[i].config.tasks.weight[1], 0);
  }
}

TEST(TrainRecipe, RefusesMalformedRecipesNamingTheKey) {
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {R"({"stages": []})", "r.json: stages: the list is empty"},
      {R"({"stages": {}})", "r.json: stages: must be a list"},
      {R"({"stages": [3]})", "r.json: stages[0]: must be an object"},
      {R"({"stages": [{"total_steps": 10}]})", "r.json: stages[0].name: required"},
      {R"({"stages": [{"name": "Base!", "total_steps": 10}]})", "stages[0].name: \"Base!\" must match"},
      {R"({"stages": [{"name": "a", "total_steps": 10}, {"name": "a", "total_steps": 10}]})",
       "r.json: stages[1].name: \"a\" names two stages"},
      {R"({"stages": [{"name": "a"}]})", "r.json: stages[0].total_steps: required"},
      {R"({"stages": [{"name": "a", "total_steps": 0}]})", "r.json: stages[0].total_steps: must be a positive"},
      {R"({"stages": [{"name": "a", "total_steps": -5}]})", "stages[0].total_steps: must be a positive"},
      {R"({"stages": [{"name": "a", "total_steps": 1.5}]})", "stages[0].total_steps: must be a positive"},
      {R"({"stages": [{"name": "a", "total_steps": 10, "bogus": 1}]})", "r.json: stages[0].bogus: unknown key"},
      {R"({"stages": [{"name": "a", "total_steps": 10, "ppo": {"epochz": 1}}]})",
       "r.json: stages[0].ppo.epochz: unknown key"},
      {R"({"stages": [{"name": "a", "total_steps": 10, "ppo": {"epochs": 0}}]})", "r.json: stages[0].ppo.epochs"},
      {R"({"stages": [{"name": "a", "total_steps": 10, "seed": 3}]})", "r.json: stages[0].seed: set once"},
      {R"({"stages": [{"name": "a", "total_steps": 10, "threads": 1}]})", "r.json: stages[0].threads: set once"},
      {R"({"stages": [{"name": "a", "total_steps": 10, "agent": {"hidden": 64}}]})",
       "r.json: stages[0].agent.hidden: the network shape is shared"},
      {R"({"stages": [{"name": "a", "total_steps": 10, "guide": {"coef": null}}]})",
       "r.json: stages[0].guide.coef: null"},
      {R"({"total_steps": 10, "stages": [{"name": "a", "total_steps": 10}]})", "r.json: total_steps: set per stage"},
      {R"({"bogus": 1, "stages": [{"name": "a", "total_steps": 10}]})", "r.json: bogus: unknown key"},
      {R"({"stages": [{"name": "a", "total_steps": 10}])", "r.json: not valid JSON"},
  };
  for (const Case& c : cases) {
    const std::string err = error_of(c.text);
    EXPECT_NE(err.find(c.expect), std::string::npos) << c.text << "\n  gave: " << err;
  }
}

// Every config committed under policies/configs/ loads through the strict loader; each
// recipe_*.json is a staged recipe of at least two stages.
TEST(TrainRecipe, ShippedRecipesLoad) {
  int recipes = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(GEAR_SOURCE_DIR) + "/policies/configs")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".json") continue;
    TrainRecipe r;
    ASSERT_NO_THROW(r = load_train_recipe(e.path().string())) << name;
    if (name.rfind("recipe_", 0) != 0) continue;
    ++recipes;
    EXPECT_TRUE(r.staged) << name;
    EXPECT_GE(r.stages.size(), 2u) << name;
  }
  EXPECT_GE(recipes, 4);
}

}  // namespace
}  // namespace gear::policies
