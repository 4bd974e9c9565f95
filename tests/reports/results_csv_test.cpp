// Tests reports/results_csv.cpp: one row per variant × task × split, a constant column
// count, and quoting of fields that hold commas or quotes.
#include "reports/results_csv.h"

#include <gtest/gtest.h>

#include <sstream>

#include "synthetic_report.h"

namespace gear::reports {
namespace {

// splits one CSV line, honouring quotes
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      out.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

TEST(ResultsCsv, OneRowPerVariantTaskSplit) {
  EvalReport r = testing::synthetic_report(true);
  r.policies[1].policy = "runs/a,b \"x\"/policy";
  std::istringstream in(results_csv(r));
  std::string line;
  std::getline(in, line);
  const auto header = split_csv(line);
  EXPECT_EQ(header[0], "variant");
  EXPECT_NE(std::find(header.begin(), header.end(), "success_ci_lo"), header.end());
  EXPECT_NE(std::find(header.begin(), header.end(), "exit_crash_low"), header.end());
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) rows.push_back(split_csv(line));
  ASSERT_EQ(rows.size(), 10u);
  for (const auto& row : rows) EXPECT_EQ(row.size(), header.size());
  EXPECT_EQ(rows[0][0], "geometric");
  EXPECT_EQ(rows[0][1], "classical control");
  EXPECT_EQ(rows[3][4], "flip");
  EXPECT_EQ(rows[3][5], "ood");
  EXPECT_EQ(rows[9][2], "runs/a,b \"x\"/policy");  // quoted field survives
  const auto& m = r.policies[0].runs[1].metrics[1];
  EXPECT_EQ(std::stoi(rows[3][6]), m.episodes);
  EXPECT_DOUBLE_EQ(std::stod(rows[3][8]), m.success_rate);  // full precision
}

}  // namespace
}  // namespace gear::reports
