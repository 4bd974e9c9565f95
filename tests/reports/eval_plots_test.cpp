// Tests reports/eval_plots.cpp: the expected figures are written for recorded episodes,
// none for scenarios whose command does not vary, and file names are safe.
#include "reports/eval_plots.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "synthetic_report.h"

namespace gear::reports {
namespace {

namespace fs = std::filesystem;

TEST(EvalPlots, WritesTheFigures) {
  const fs::path dir = fs::temp_directory_path() / ("gear_eval_plots_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto files = write_eval_plots(testing::synthetic_report(true), dir.string());
  auto has = [&](const std::string& f) {
    return std::find(files.begin(), files.end(), f) != files.end();
  };
  EXPECT_TRUE(has("trajectories_classical-control_smoke-hover.png"));
  EXPECT_TRUE(has("trajectories_emlp-multihead-film_smoke-flip.png"));
  EXPECT_TRUE(has("timeseries_classical-control_smoke-flip.png"));
  EXPECT_TRUE(has("sr_vs_cmd_smoke-flip.png"));
  EXPECT_FALSE(has("sr_vs_cmd_smoke-hover.png"));  // hover's command is constant
  EXPECT_EQ(files.size(), 9u);
  for (const auto& f : files) {
    const cv::Mat img = cv::imread((dir / f).string());
    ASSERT_FALSE(img.empty()) << f;
    // not blank: a good share of non-white pixels
    cv::Mat gray;
    cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(gray < 200), img.total() / 200) << f;
  }
  fs::remove_all(dir);
}

// a campaign's 20-odd policies: the success-rate figure grows to hold its legend beside
// the axes (a corner box of 20 entries would not fit and was left out)
TEST(EvalPlots, ManyPoliciesGetALegendBesideTheAxes) {
  const fs::path dir = fs::temp_directory_path() / ("gear_eval_plots_many_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  EvalReport r = testing::synthetic_report(true);
  const PolicyRecord gear = r.policies[1];
  for (int i = 0; i < 20; ++i) {
    PolicyRecord p = gear;
    p.label = "emlp-multihead-film seed " + std::to_string(i + 2);
    r.policies.push_back(p);
  }
  write_eval_plots(r, dir.string());
  const cv::Mat many = cv::imread((dir / "sr_vs_cmd_smoke-flip.png").string());
  ASSERT_FALSE(many.empty());
  EXPECT_EQ(many.cols, 1200);
  EXPECT_GE(many.rows, 8 + 20 * 23);  // 22 policies and the training-range entry
  write_eval_plots(testing::synthetic_report(true), dir.string());
  const cv::Mat two = cv::imread((dir / "sr_vs_cmd_smoke-flip.png").string());
  EXPECT_EQ(two.cols, 900);  // two policies: the legend stays in a corner, as before
  EXPECT_EQ(two.rows, 520);
  fs::remove_all(dir);
}

TEST(EvalPlots, FileSlug) {
  EXPECT_EQ(file_slug("classical control"), "classical-control");
  EXPECT_EQ(file_slug("../Paper/Hover.json"), "---paper-hover-json");
  EXPECT_EQ(file_slug(""), "unnamed");
}

}  // namespace
}  // namespace gear::reports
