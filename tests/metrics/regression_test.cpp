// Tests metrics/regression.cpp and metrics/baseline_json.cpp: the Wilson-floor verdict,
// missing rows, JSON round trip, and strict refusal of malformed baselines.
#include "metrics/regression.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace gear::metrics {
namespace {

namespace fs = std::filesystem;
using harness::Task;

SplitMetrics row(Task t, Split s, int successes, int episodes) {
  SplitMetrics m;
  m.task = t;
  m.split = s;
  m.episodes = episodes;
  m.successes = successes;
  m.success_rate = double(successes) / episodes;
  m.success_ci = wilson_interval(successes, episodes);
  return m;
}

Baseline example_baseline() {
  Baseline b;
  b.scenarios = {"scenarios/smoke/hover.json"};
  b.policies = {"geometric"};
  b.entries = {{"geometric", Task::hover, Split::all, 64, 64}};
  return b;
}

TEST(Regression, PassesWithinTheWilsonMargin) {
  // baseline 64/64: Wilson lower bound 0.9434, so 61/64 = 0.953 passes, 60/64 fails
  const Baseline b = example_baseline();
  auto v = check_regression(b, {{"geometric", {row(Task::hover, Split::all, 61, 64)}}});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_TRUE(v[0].found);
  EXPECT_TRUE(v[0].pass) << v[0].message;
  EXPECT_NEAR(v[0].base_ci.lo, 0.9434, 1e-4);
  v = check_regression(b, {{"geometric", {row(Task::hover, Split::all, 60, 64)}}});
  EXPECT_FALSE(v[0].pass);
  EXPECT_NE(v[0].message.find("REGRESSION"), std::string::npos) << v[0].message;
  // improvements always pass
  Baseline low = b;
  low.entries[0].successes = 10;
  v = check_regression(low, {{"geometric", {row(Task::hover, Split::all, 64, 64)}}});
  EXPECT_TRUE(v[0].pass);
}

TEST(Regression, MissingRowFails) {
  const Baseline b = example_baseline();
  auto v = check_regression(b, {{"geometric", {row(Task::flip, Split::all, 64, 64)}}});
  EXPECT_FALSE(v[0].found);
  EXPECT_FALSE(v[0].pass);
  v = check_regression(b, {{"other", {row(Task::hover, Split::all, 64, 64)}}});
  EXPECT_FALSE(v[0].pass);
}

TEST(Regression, JsonRoundTrip) {
  const fs::path dir = fs::temp_directory_path() / ("gear_regression_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "baseline.json").string();
  Baseline b = make_baseline(
      {"scenarios/smoke/hover.json", "scenarios/smoke/flip.json"},
      {{"geometric", {row(Task::hover, Split::all, 63, 64), row(Task::flip, Split::id, 30, 40)}}});
  b.policies.push_back("p/policy");
  b.entries.push_back({"p/policy", Task::roll, Split::all, 8, 4});
  b.sha256["p/policy"] = std::string(64, 'a');
  save_baseline(b, path);
  const Baseline r = load_baseline(path);
  EXPECT_EQ(r.scenarios, b.scenarios);
  EXPECT_EQ(r.policies, b.policies);
  ASSERT_EQ(r.entries.size(), 3u);
  EXPECT_EQ(r.sha256, b.sha256);
  EXPECT_EQ(r.entries[1].task, Task::flip);
  EXPECT_EQ(r.entries[1].split, Split::id);
  EXPECT_EQ(r.entries[1].successes, 30);
  EXPECT_EQ(r.entries[1].episodes, 40);
  fs::remove_all(dir);
}

// each malformed baseline is refused with a message naming the key at fault
TEST(Regression, StrictLoader) {
  const fs::path dir = fs::temp_directory_path() / ("gear_regression_strict_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string head =
      R"({"format": "gear-baseline", "version": 1, "scenarios": ["s.json"], "policies": ["geometric"], )";
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {head + R"("entries": [], "extra": 1})", "extra"},
      {head + R"("entries": [{"policy": "geometric", "task": "hover", "split": "all", "episodes": 10}]})",
       "successes"},
      {head + R"("entries": [{"policy": "geometric", "task": "hoover", "split": "all", "episodes": 10, "successes": 1}]})",
       "hoover"},
      {head + R"("entries": [{"policy": "geometric", "task": "hover", "split": "both", "episodes": 10, "successes": 1}]})",
       "split"},
      {head + R"("entries": [{"policy": "geometric", "task": "hover", "split": "all", "episodes": 10, "successes": 11}]})",
       "exceeds"},
      {head + R"("entries": [{"policy": "nn", "task": "hover", "split": "all", "episodes": 10, "successes": 1}]})",
       "policies"},
      {head + R"("entries": [{"policy": "geometric", "task": "hover", "split": "all", "episodes": "ten", "successes": 1}]})",
       "episodes"},
      {head + R"("entries": []})", "entries: is empty"},
      {head + R"("entries": [{"policy": "geometric", "task": "hover", "split": "all", "episodes": 10, "successes": 5, "success_rate": 0.9}]})",
       "success_rate: 0.9 is not successes/episodes"},
      {head + R"("sha256": {"other": "ab"}, "entries": [{"policy": "geometric", "task": "hover", "split": "all", "episodes": 10, "successes": 5}]})",
       "sha256.other: is not in"},
      {head + R"("entries": [{"policy": "geometric", "task": "hover", "split": "all", "episodes": 10, "successes": 5},
                              {"policy": "geometric", "task": "hover", "split": "all", "episodes": 10, "successes": 5}]})",
       "entries[1]: repeats entries[0]"},
      {R"({"format": "gear-baseline", "version": 1, "scenarios": ["s.json"], "policies": ["geometric", "p/policy"],
           "entries": [{"policy": "geometric", "task": "hover", "split": "all", "episodes": 10, "successes": 5}]})",
       "policies[1]: \"p/policy\" has no entries"},
      {R"({"format": "gear-baseline", "version": 2})", "version"},
      {"{not json", "not valid JSON"},
  };
  for (const Case& c : cases) {
    const std::string path = (dir / "bad.json").string();
    std::ofstream(path) << c.text;
    try {
      load_baseline(path);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(load_baseline((dir / "missing.json").string()), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gear::metrics
