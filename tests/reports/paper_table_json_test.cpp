// Tests reports/paper_table_json.cpp: the committed copy of Table I parses, matches the
// shared original when that is present, and malformed tables are refused by key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "reports/paper_table.h"

namespace gear::reports {
namespace {

namespace fs = std::filesystem;
const std::string kCopy = std::string(GEAR_SOURCE_DIR) + "/reports/paper_table1.json";

TEST(PaperTable, CommittedCopyParses) {
  const PaperTable t = load_paper_table(kCopy);
  ASSERT_EQ(t.rows.size(), 10u);
  EXPECT_EQ(t.rows.front().variant, "mlp-backbone");
  const PaperRow* gear = t.find("emlp-multihead-film");
  ASSERT_NE(gear, nullptr);
  EXPECT_DOUBLE_EQ(gear->task[int(harness::Task::hover)].success_pct, 99.90);
  EXPECT_DOUBLE_EQ(gear->task[int(harness::Task::roll)].error, 0.1082);
  EXPECT_EQ(t.find("geometric"), nullptr);
}

TEST(PaperTable, CopyMatchesSharedOriginal) {
  const fs::path original = fs::path(GEAR_SOURCE_DIR) / "../shared/paper/table1.json";
  if (!fs::exists(original)) GTEST_SKIP() << "no shared original next to this checkout";
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  EXPECT_EQ(slurp(original), slurp(kCopy));
}

TEST(PaperTable, MalformedIsRefused) {
  const fs::path dir = fs::temp_directory_path() / ("gear_paper_table_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "t.json").string();
  std::ofstream(path) << R"({"rows": [{"variant": "x", "hover": [1, 2]}]})";
  try {
    load_paper_table(path);
    ADD_FAILURE() << "accepted a 2-number cell";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rows[0].hover"), std::string::npos) << e.what();
  }
  EXPECT_THROW(find_paper_table((dir / "missing.json").string()), std::runtime_error);
  EXPECT_EQ(find_paper_table(path), path);
  fs::remove_all(dir);
}

// the searched table is named relative to the working directory (no machine's absolute
// path in committed reports)
TEST(PaperTable, SearchedPathIsRelative) {
  fs::current_path(GEAR_SOURCE_DIR);
  const auto found = find_paper_table("");
  ASSERT_TRUE(found);
  EXPECT_FALSE(fs::path(*found).is_absolute()) << *found;
  EXPECT_TRUE(fs::is_regular_file(*found)) << *found;
}

}  // namespace
}  // namespace gear::reports
