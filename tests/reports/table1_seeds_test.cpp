// Tests of reports/table1_seeds(.cpp, _json.cpp, table1_chart.cpp): grouping by variant
// with across-seed intervals, the verdict rule (supported / contradicted / cannot tell /
// not enough seeds / not trained), the IQM from 3 seeds up, and what table1.md, table1.json
// and the chart hold.
#include "reports/table1_seeds.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace gear::reports {
namespace {

using harness::Task;
using metrics::Split;

// one seed's metrics: the same success rate on every task and split
SeedRun run(const std::string& v, std::uint64_t seed, double sr) {
  SeedRun r{v, seed, "policies/" + v + "/seed" + std::to_string(seed) + "/policy", "abcdef0123456789", {}};
  for (Task t : harness::kAllTasks) {
    for (Split s : metrics::kAllSplits) {
      metrics::SplitMetrics m;
      m.task = t, m.split = s, m.episodes = 100, m.successes = static_cast<int>(100 * sr);
      m.success_rate = sr, m.scd = 1 - sr, m.error_mean = 2 * (1 - sr);
      r.metrics.push_back(m);
    }
  }
  return r;
}

const Finding& finding(const Table1& t, const std::string& starts) {
  for (const Finding& f : t.findings)
    if (f.claim.rfind(starts, 0) == 0) return f;
  throw std::runtime_error("no finding " + starts);
}

TEST(Table1Seeds, GroupsByVariantWithIntervalsAcrossSeeds) {
  const Table1 t = make_table1({run("a", 1, 0.8), run("b", 1, 0.5), run("a", 2, 0.9), run("a", 3, 1.0)}, {"a", "b", "c"});
  ASSERT_EQ(t.variants.size(), 2u);  // c has no runs
  EXPECT_EQ(t.untrained, (std::vector<std::string>{"c"}));
  // a, seeds 0.8 / 0.9 / 1.0: the t-interval's top (1.148) is clipped to 1
  EXPECT_DOUBLE_EQ(t.variants[0].find(Task::hover, Split::all)->success_rate.hi, 1.0);
  EXPECT_EQ(t.variants[0].seeds, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_NEAR(t.variants[0].mean_success.mean, 0.9, 1e-12);
  // t_{2}(0.975) = 4.303, s = 0.1, n = 3 (the lower end; the upper is clipped at 1)
  EXPECT_NEAR(0.9 - t.variants[0].mean_success.lo, 4.302652729911275 * 0.1 / std::sqrt(3.0), 1e-9);
  EXPECT_DOUBLE_EQ(t.variants[0].mean_success.hi, 1.0);
  const metrics::SeedAggregate* roll = t.variants[0].find(Task::roll, Split::ood);
  ASSERT_NE(roll, nullptr);
  EXPECT_NEAR(roll->scd.mean, 0.1, 1e-12);
  EXPECT_EQ(t.variants[1].mean_success.n, 1);
}

// IQM over (seed, task) from 3 seeds up: one seed that fails one task moves the mean, not
// the IQM; the interval repeats and does not depend on the table's other variants
TEST(Table1Seeds, InterquartileMeanFromThreeSeedsUp) {
  SeedRun failing = run("a", 3, 0.9);
  for (auto& m : failing.metrics)
    if (m.task == Task::hover) m.success_rate = 0.0, m.successes = 0;
  const std::vector<SeedRun> a = {run("a", 1, 0.9), run("a", 2, 0.9), failing};
  std::vector<SeedRun> all = a;
  for (const auto& r : {run("b", 1, 0.5), run("b", 2, 0.6), run("b", 3, 0.7), run("c", 1, 0.5), run("c", 2, 0.6)})
    all.push_back(r);
  const Table1 t = make_table1(all, {"a", "b", "c"});
  ASSERT_EQ(t.variants.size(), 3u);
  const VariantSeeds& va = t.variants[0];
  ASSERT_TRUE(va.has_iqm());
  EXPECT_NEAR(va.mean_success.mean, (0.9 * 11 + 0.0) / 12, 1e-12);
  // 12 scores: 0 x 3 (hover of seed 3), 0.9 x 9; the 3 lowest and 3 highest dropped: 0.9,
  // and no replicate holds more than 3 zeros (hover has 3 draws), so the interval is 0.9 too
  EXPECT_NEAR(va.iqm_success.iqm, 0.9, 1e-12);
  EXPECT_NEAR(va.iqm_success.lo, 0.9, 1e-12);
  EXPECT_NEAR(va.iqm_success.hi, 0.9, 1e-12);
  EXPECT_EQ(va.iqm_success.reps, kIqmReps);
  // b: seeds at 0.5 / 0.6 / 0.7 on every task: IQM 0.6, replicates range over [0.5, 0.7]
  const VariantSeeds& vb = t.variants[1];
  ASSERT_TRUE(vb.has_iqm());
  EXPECT_NEAR(vb.iqm_success.iqm, 0.6, 1e-12);
  EXPECT_GE(vb.iqm_success.lo, 0.5 - 1e-12);
  EXPECT_LT(vb.iqm_success.lo, 0.6);
  EXPECT_GT(vb.iqm_success.hi, 0.6);
  EXPECT_LE(vb.iqm_success.hi, 0.7 + 1e-12);
  EXPECT_FALSE(t.variants[2].has_iqm());  // two seeds
  const Table1 alone = make_table1({all[3], all[4], all[5]}, {"b"});
  EXPECT_EQ(alone.variants[0].iqm_success.lo, vb.iqm_success.lo);
  EXPECT_EQ(alone.variants[0].iqm_success.hi, vb.iqm_success.hi);

  const std::string md = table1_markdown(t, nullptr, "");
  const auto at = md.find("## Interquartile mean across seeds and tasks");
  ASSERT_NE(at, std::string::npos) << md;
  const std::string section = md.substr(at, md.find("## Findings") - at);
  EXPECT_NE(section.find("| a | 3 | 90.00 [90.00, 90.00] | 82.50 ["), std::string::npos) << section;
  EXPECT_NE(section.find("| b | 3 | 60.00 ["), std::string::npos) << section;
  EXPECT_EQ(section.find("| c |"), std::string::npos) << section;  // two seeds: no IQM row
  const auto j = nlohmann::json::parse(table1_json(t, nullptr));
  EXPECT_NEAR(j["variants"][1]["iqm_success_rate"]["iqm"].get<double>(), 0.6, 1e-12);
  EXPECT_EQ(j["variants"][1]["iqm_success_rate"]["bootstrap_seed"].get<std::uint64_t>(), kIqmSeed);
  EXPECT_TRUE(j["variants"][2]["iqm_success_rate"].is_null());
}

TEST(Table1Seeds, VerdictsFollowTheIntervals) {
  Table1 t = make_table1({run("emlp-multihead-film", 1, 0.900), run("emlp-multihead-film", 2, 0.902),  // GEAR
                          run("mlp-baseline-xing", 1, 0.50), run("mlp-baseline-xing", 2, 0.52),      // far below
                          run("mlp-multihead-film", 1, 0.89), run("mlp-multihead-film", 2, 0.93),    // overlaps
                          run("emlp-multihead-ifilm", 1, 0.970), run("emlp-multihead-ifilm", 2, 0.972),  // above
                          run("emlp-multihead", 1, 0.4)},                                              // one seed
                         {"emlp-multihead-film", "mlp-baseline-xing", "mlp-multihead-film", "emlp-multihead-ifilm",
                          "emlp-multihead"});
  t.findings = judge_claims(t, nullptr);
  EXPECT_EQ(finding(t, "GEAR beats the Xing").verdict, Verdict::supported);
  EXPECT_EQ(finding(t, "Equivariance helps overall").verdict, Verdict::cannot_tell);
  EXPECT_EQ(finding(t, "FiLM conditioning beats IFiLM").verdict, Verdict::contradicted);
  EXPECT_EQ(finding(t, "FiLM is what makes the multi-head EMLP").verdict, Verdict::not_enough_seeds);
  EXPECT_EQ(finding(t, "The multi-head critic").verdict, Verdict::missing);
  // ifilm lies wholly above GEAR: that decides it although not all ten are trained
  EXPECT_EQ(finding(t, "GEAR (`emlp-multihead-film`) has the highest").verdict, Verdict::contradicted);
  EXPECT_EQ(finding(t, "The EMLP backbone alone").verdict, Verdict::missing);
}

TEST(Table1Seeds, MarkdownAndJsonHoldEveryRowAndTheFindings) {
  Table1 t = make_table1({run("emlp-multihead-film", 1, 0.9), run("emlp-multihead-film", 2, 0.8)},
                         {"emlp-multihead-film", "mlp-film"});
  PaperTable paper;
  paper.path = "table1.json";
  PaperRow row;
  row.variant = "emlp-multihead-film";
  for (auto& c : row.task) c = {true, 98.0, 0.1, 0.2};
  paper.rows.push_back(row);
  t.findings = judge_claims(t, &paper);
  const std::string md = table1_markdown(t, &paper, "PROVENANCE\n");
  EXPECT_NE(md.find("| **emlp-multihead-film** | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| emlp-multihead-film | paper | 98.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("85.00 ["), std::string::npos) << md;  // mean of 90 and 80 with its interval
  EXPECT_NE(md.find("## Findings"), std::string::npos);
  EXPECT_NE(md.find("| emlp-multihead-film | 2 | 80.00 |"), std::string::npos) << md;  // per-seed row
  EXPECT_NE(md.find("PROVENANCE"), std::string::npos);
  EXPECT_NE(md.find("| **mlp-film** | 0 | not trained yet |"), std::string::npos) << md;
  const auto j = nlohmann::json::parse(table1_json(t, &paper));
  EXPECT_EQ(j["variants"][0]["seeds"].size(), 2u);
  EXPECT_NEAR(j["variants"][0]["mean_success_rate"]["mean"].get<double>(), 0.85, 1e-12);
  EXPECT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["findings"].size(), t.findings.size());
  const std::string png = table1_chart_png(t, &paper);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

}  // namespace
}  // namespace gear::reports
