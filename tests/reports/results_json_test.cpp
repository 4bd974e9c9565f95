// Tests reports/results_json.cpp on a synthetic report: required keys, one row per
// policy × task × split, fractions and intervals, single- vs multi-policy top level.
#include "reports/results_json.h"

#include <gtest/gtest.h>

#include "synthetic_report.h"

namespace gear::reports {
namespace {

TEST(ResultsJson, RequiredKeysAndRows) {
  const EvalReport r = testing::synthetic_report(true);
  const nlohmann::json j = results_json(r);
  for (const char* key : {"policy", "policy_sha256", "variant", "policies", "scenarios", "seed",
                          "threads", "git_rev", "build", "env_steps", "wall_s", "env_steps_per_s",
                          "results"})
    EXPECT_TRUE(j.contains(key)) << key;
  // several policies: no single top-level policy, one entry each in "policies"
  EXPECT_TRUE(j["policy"].is_null());
  ASSERT_EQ(j["policies"].size(), 2u);
  EXPECT_EQ(j["policies"][1]["policy_sha256"], std::string(64, 'c'));
  EXPECT_TRUE(j["policies"][0]["policy_sha256"].is_null());
  EXPECT_EQ(j["git_rev"], "abc123");
  for (const char* key : {"git_rev", "compiler", "build_type", "simd", "cpu", "libc"})
    EXPECT_TRUE(j["build"].contains(key)) << key;
  EXPECT_EQ(j["build"]["cpu"], r.build.cpu);
  ASSERT_EQ(j["scenarios"].size(), 2u);
  EXPECT_EQ(j["scenarios"][1]["path"], "scenarios/smoke/flip.json");
  EXPECT_EQ(j["scenarios"][1]["sha256"], std::string(64, 'b'));
  EXPECT_EQ(j["scenarios"][1]["train"], nlohmann::json({4.0, 6.0}));

  // hover: id + all (no OOD commands); flip: id + ood + all; for each of two policies
  ASSERT_EQ(j["results"].size(), 10u);
  for (const auto& row : j["results"]) {
    for (const char* key : {"task", "split", "episodes", "success_rate", "success_ci", "scd",
                            "error_mean", "error_name", "exits", "policy", "variant"})
      EXPECT_TRUE(row.contains(key)) << key;
    const double sr = row["success_rate"];
    EXPECT_GE(sr, 0.0);
    EXPECT_LE(sr, 1.0);
    ASSERT_EQ(row["success_ci"].size(), 2u);
    EXPECT_LE(row["success_ci"][0].get<double>(), sr);
    EXPECT_GE(row["success_ci"][1].get<double>(), sr);
    int exits = 0;
    for (const auto& [status, n] : row["exits"].items()) exits += n.get<int>();
    EXPECT_EQ(exits, row["episodes"].get<int>());
  }
  const auto& flip_ood = j["results"][3];
  EXPECT_EQ(flip_ood["task"], "flip");
  EXPECT_EQ(flip_ood["split"], "ood");
  EXPECT_EQ(flip_ood["error_name"], "ang_err_rad_s");
  EXPECT_EQ(flip_ood["variant"], "geometric");
  const auto& m = r.policies[0].runs[1].metrics[1];
  EXPECT_EQ(flip_ood["episodes"], m.episodes);
  EXPECT_DOUBLE_EQ(flip_ood["scd"].get<double>(), m.scd);
}

TEST(ResultsJson, SinglePolicyTopLevel) {
  const nlohmann::json j = results_json(testing::synthetic_report(false));
  EXPECT_EQ(j["policy"], "geometric");
  EXPECT_EQ(j["variant"], "geometric");
  EXPECT_TRUE(j["policy_sha256"].is_null());  // built-in controller: no file
  EXPECT_EQ(j["results"].size(), 5u);
  EXPECT_TRUE(j["seed"].is_null());
}

}  // namespace
}  // namespace gear::reports
