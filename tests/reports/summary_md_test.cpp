// Tests reports/summary_md.cpp: the Table I layout, our rows beside the paper's, the
// classical-control row, and the per-split table.
#include "reports/summary_md.h"

#include <gtest/gtest.h>

#include "synthetic_report.h"

namespace gear::reports {
namespace {

PaperTable small_paper() {
  PaperTable t;
  t.path = "table1.json";
  PaperRow mlp{"mlp-backbone", {}};
  mlp.task[0] = {true, 98.34, 0.0067, 0.0733};
  PaperRow gear{"emlp-multihead-film", {}};
  gear.task[0] = {true, 99.90, 0.0001, 0.0795};
  gear.task[1] = {true, 95.80, 0.3900, 9.4787};
  t.rows = {mlp, gear};
  return t;
}

std::size_t line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  if (pos == std::string::npos) return std::string::npos;
  return static_cast<std::size_t>(std::count(text.begin(), text.begin() + pos, '\n'));
}

TEST(SummaryMd, TableOneLayoutWithPaperRows) {
  const EvalReport r = testing::synthetic_report(true);
  const PaperTable paper = small_paper();
  const std::string md = summary_markdown(r, &paper);
  EXPECT_NE(md.find("| Method | Source | Hover SR (%) ↑ | Hover SCD ↓ | Hover.Err (m) ↓ |"),
            std::string::npos)
      << md;
  // our GEAR row sits right above the paper's GEAR row; the classical controller follows
  const auto ours = line_of(md, "| emlp-multihead-film | **ours** |");
  const auto theirs = line_of(md, "| emlp-multihead-film | paper | 99.90 | 0.0001 | 0.0795 |");
  ASSERT_NE(ours, std::string::npos) << md;
  ASSERT_NE(theirs, std::string::npos) << md;
  EXPECT_EQ(ours + 1, theirs);
  EXPECT_GT(line_of(md, "| classical control | **ours** |"), theirs);
  EXPECT_NE(md.find("| mlp-backbone | paper | 98.34 |"), std::string::npos);
  // tasks that were not run show dashes
  EXPECT_NE(md.find("— | — | — |"), std::string::npos);
  // our hover numbers: success rate in percent with two decimals
  const auto& hover_all = r.policies[0].runs[0].metrics.back();
  char sr[128];
  std::snprintf(sr, sizeof sr, "| classical control | **ours** | %.2f |", 100 * hover_all.success_rate);
  EXPECT_NE(md.find(sr), std::string::npos) << md;
  // per-split table holds the OOD flip row with its Wilson interval
  EXPECT_NE(md.find("| classical control | smoke-flip | flip | ood |"), std::string::npos);
  // the note on where our error definitions differ follows the table, before the splits
  const auto note = md.find("**Errors are ours, not always the paper's quantity.**");
  ASSERT_NE(note, std::string::npos) << md;
  EXPECT_NE(md.find("Ang.Err: the mean body-rate error over the loop's steps", note), std::string::npos);
  EXPECT_LT(note, md.find("## Per split"));
  EXPECT_GT(note, md.find("| classical control | **ours** |"));
}

// a task with several scenarios: the Table I columns say which one they show
TEST(SummaryMd, SaysWhichScenarioATaskWithSeveralShows) {
  EvalReport r = testing::synthetic_report(false);
  EXPECT_EQ(summary_markdown(r, nullptr).find("columns: the first of its"), std::string::npos);
  r.scenarios.push_back({"scenarios/validation/flip.json", std::string(64, 'd'), "validation-flip",
                         harness::Task::flip, 52, 13, {2, 8}, {4, 6}});
  r.policies[0].runs.push_back(testing::synthetic_run(harness::Task::flip, 2, 52));
  const std::string md = summary_markdown(r, nullptr);
  EXPECT_NE(md.find("Flip columns: the first of its 2 scenarios, `scenarios/smoke/flip.json`"), std::string::npos)
      << md;
  EXPECT_EQ(md.find("Hover columns:"), std::string::npos);
}

TEST(SummaryMd, WithoutPaperTable) {
  const std::string md = summary_markdown(testing::synthetic_report(false), nullptr);
  EXPECT_NE(md.find("not found"), std::string::npos);
  EXPECT_NE(md.find("| classical control | **ours** |"), std::string::npos);
  EXPECT_EQ(md.find("| paper |"), std::string::npos);
}

}  // namespace
}  // namespace gear::reports
