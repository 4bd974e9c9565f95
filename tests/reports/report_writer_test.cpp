// Tests reports/report_writer.cpp: a complete report lands in DIR; a failure while
// writing leaves DIR exactly as it was and no staging directory behind; foreign
// directories are never replaced.
#include "reports/report_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "synthetic_report.h"

namespace gear::reports {
namespace {

namespace fs = std::filesystem;

class ReportWriter : public ::testing::Test {
 protected:
  void SetUp() override {
    root = fs::temp_directory_path() /
           ("gear_report_writer_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root);
    fs::create_directories(root);
  }
  void TearDown() override { fs::remove_all(root); }
  std::size_t entries(const fs::path& p) {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(p), fs::directory_iterator()));
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  fs::path root;
  const std::string paper = std::string(GEAR_SOURCE_DIR) + "/reports/paper_table1.json";
};

TEST_F(ReportWriter, WritesEverything) {
  const fs::path out = root / "nested" / "eval";
  const auto files = write_eval_report(testing::synthetic_report(), out.string(), {paper, true, {}});
  for (const char* f : {"results.json", "results.csv", "summary.md"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
    EXPECT_NE(std::find(files.begin(), files.end(), f), files.end()) << f;
  }
  EXPECT_TRUE(fs::exists(out / "plots" / "trajectories_classical-control_smoke-flip.png"));
  EXPECT_TRUE(fs::exists(out / "plots" / "sr_vs_cmd_smoke-flip.png"));
  const auto j = nlohmann::json::parse(slurp(out / "results.json"));
  EXPECT_EQ(j["paper_table"], paper);
  EXPECT_NE(slurp(out / "summary.md").find("| emlp-multihead-film | paper | 99.90 |"),
            std::string::npos);
  EXPECT_EQ(entries(out.parent_path()), 1u);  // no staging or old directory left
}

// a staging folder a killed run left beside DIR (its pid gone) is removed by the next
// write; one of a live process (this one) stays
TEST_F(ReportWriter, RemovesTheStagingFolderOfAKilledRun) {
  const fs::path out = root / "eval";
  const fs::path dead = root / ".eval.staging-999999999-1", live = root / (".eval.staging-" + std::to_string(::getpid()) + "-1");
  const fs::path other = root / ".evaluation.staging-999999999-1";  // another DIR's
  for (const fs::path& p : {dead, live, other}) {
    fs::create_directories(p);
    std::ofstream(p / "results.json") << "{}";
  }
  write_eval_report(testing::synthetic_report(), out.string(), {paper, false, {}});
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::is_regular_file(out / "results.json"));
}

TEST_F(ReportWriter, FailureLeavesEarlierResultsUntouched) {
  const fs::path out = root / "eval";
  write_eval_report(testing::synthetic_report(false), out.string(), {paper, false, {}});
  const std::string before = slurp(out / "results.json");
  // a malformed paper table fails after the staging directory was created
  const fs::path bad = root / "bad_table.json";
  std::ofstream(bad) << "{\"rows\": 3}";
  EXPECT_THROW(write_eval_report(testing::synthetic_report(true), out.string(), {bad.string(), true}),
               std::runtime_error);
  EXPECT_EQ(slurp(out / "results.json"), before);
  EXPECT_FALSE(fs::exists(out / "plots"));
  EXPECT_EQ(entries(root), 2u);  // eval/ and bad_table.json: no staging leftovers
  // a fresh run replaces the earlier results as a whole
  write_eval_report(testing::synthetic_report(true), out.string(), {paper, true, {}});
  EXPECT_NE(slurp(out / "results.json"), before);
  EXPECT_TRUE(fs::exists(out / "plots"));
  EXPECT_EQ(entries(root), 2u);
}

TEST_F(ReportWriter, FailureWithoutEarlierResultsLeavesNothing) {
  const fs::path out = root / "eval";
  EXPECT_THROW(write_eval_report(testing::synthetic_report(), out.string(),
                                 {(root / "missing.json").string(), true}),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(entries(root), 0u);
}

TEST_F(ReportWriter, RefusesForeignDirectories) {
  const fs::path mine = root / "home";
  fs::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "keep me";
  EXPECT_THROW(check_out_dir(mine.string()), std::runtime_error);
  EXPECT_THROW(write_eval_report(testing::synthetic_report(), mine.string(), {paper, false, {}}),
               std::runtime_error);
  EXPECT_EQ(slurp(mine / "notes.txt"), "keep me");
  EXPECT_THROW(check_out_dir((mine / "notes.txt").string()), std::runtime_error);
  EXPECT_NO_THROW(check_out_dir((root / "new").string()));
  fs::create_directories(root / "empty");
  EXPECT_NO_THROW(check_out_dir((root / "empty").string()));
}

}  // namespace
}  // namespace gear::reports
