// Tests of policies/campaign_json.cpp: every committed campaign loads; runs are seed-major and
// land where the docs say; every malformed campaign is refused naming the file and key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "policies/campaign.h"

namespace gear::policies {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class CampaignJson : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::current_path(GEAR_SOURCE_DIR);  // the campaign's paths are repo-relative
    dir_ = fs::temp_directory_path() / ("gear_campaign_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  json good() const {
    return {{"name", "t"},
            {"variants", {"emlp-multihead-film", "mlp-film"}},
            {"seeds", {1, 2}},
            {"recipe", "policies/configs/hover_smoke.json"},
            {"suite", {"scenarios/smoke/hover.json"}}};
  }
  std::string error_of(const json& j) {
    const fs::path p = dir_ / "c.json";
    std::ofstream(p) << j.dump();
    try {
      load_campaign(p.string());
    } catch (const CampaignError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

// every committed campaign loads; the Table I ones (table1*.json) name the ten variants;
// two campaigns that publish into one folder train with one recipe, so that neither
// replaces the other's runs with runs of another recipe
TEST_F(CampaignJson, ShippedCampaignsLoadAndShareFoldersOnlyWithOneRecipe) {
  std::map<std::string, std::string> recipe_of_policies_dir, recipe_of_work_dir;
  int tables = 0;
  for (const auto& e : fs::directory_iterator("campaigns")) {
    if (e.path().extension() != ".json") continue;
    const Campaign c = load_campaign(e.path().string());
    EXPECT_GE(c.seeds.size(), 2u) << e.path();
    EXPECT_EQ(c.suite.size(), 4u) << e.path();
    EXPECT_EQ(c.sha256.size(), 64u) << e.path();
    if (e.path().filename().string().rfind("table1", 0) == 0) {
      ++tables;
      EXPECT_GE(c.variants.size(), 10u) << e.path();
    }
    const auto p = recipe_of_policies_dir.emplace(c.policies_dir, c.recipe).first;
    EXPECT_EQ(p->second, c.recipe) << e.path() << " publishes into " << c.policies_dir;
    const auto w = recipe_of_work_dir.emplace(c.work_dir, c.recipe).first;
    EXPECT_EQ(w->second, c.recipe) << e.path() << " works in " << c.work_dir;
  }
  EXPECT_GE(tables, 1);
}

TEST_F(CampaignJson, RunsAreSeedMajorAndLandPerVariantAndSeed) {
  const fs::path p = dir_ / "c.json";
  std::ofstream(p) << good().dump();
  const Campaign c = load_campaign(p.string());
  const auto runs = c.runs();
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].variant, "emlp-multihead-film");
  EXPECT_EQ(runs[0].seed, 1u);
  EXPECT_EQ(runs[1].variant, "mlp-film");
  EXPECT_EQ(runs[1].seed, 1u);
  EXPECT_EQ(runs[2].seed, 2u);
  EXPECT_EQ(c.policy_dir(runs[3]), "policies/mlp-film/seed2");
  EXPECT_EQ(c.work_run_dir(runs[3]), "runs/campaign/mlp-film/seed2");
  EXPECT_EQ(c.threads, 2);
  EXPECT_EQ(c.episodes, 0);
}

TEST_F(CampaignJson, RefusesMalformedCampaignsNamingTheKey) {
  struct Case {
    json patch;
    const char* expect;
  };
  const Case cases[] = {
      {{{"variants", {"emlp-multihead-film", "nope"}}}, "variants[1]: \"nope\" is not a variant"},
      {{{"variants", {"mlp-film", "mlp-film"}}}, "variants[1]: \"mlp-film\" is listed twice"},
      {{{"variants", json::array()}}, "variants: the list is empty"},
      {{{"seeds", json::array()}}, "seeds: the list is empty"},
      {{{"seeds", {1, 1}}}, "seeds[1]: 1 is listed twice"},
      {{{"seeds", {1, -2}}}, "seeds[1]: must be an integer in [0, 2^62]"},
      {{{"seeds", "1"}}, "seeds: must be a list"},
      {{{"recipe", "policies/configs/missing.json"}}, "recipe: no such file: policies/configs/missing.json"},
      {{{"recipe", "scenarios/smoke/hover.json"}}, "recipe: "},
      {{{"suite", {"scenarios/smoke/nope.json"}}}, "suite[0]: "},
      {{{"suite", json::array()}}, "suite: the list is empty"},
      {{{"episodes", -1}}, "episodes: must be an integer in [0, 1000000]"},
      {{{"threads", 1000}}, "threads: must be an integer in [1, 256]"},
      {{{"bogus", 1}}, "bogus: unknown key"},
      {{{"name", ""}}, "name: must be a non-empty string"},
  };
  for (const Case& c : cases) {
    json j = good();
    j.merge_patch(c.patch);
    const std::string err = error_of(j);
    EXPECT_NE(err.find(std::string((dir_ / "c.json").string()) + ": " + c.expect), std::string::npos)
        << c.patch.dump() << "\n  gave: " << err;
  }
  json no_recipe = good();
  no_recipe.erase("recipe");
  EXPECT_NE(error_of(no_recipe).find("recipe: required"), std::string::npos);
}

}  // namespace
}  // namespace gear::policies
