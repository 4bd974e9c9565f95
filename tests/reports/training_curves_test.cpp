// Tests of reports/training_curves: parsing of train_log.csv (nan cells, malformed rows
// named by file:line), the five PNGs written from one and from two logs, the task curves
// drawn in their colours, and no output for a log that lacks required columns.
#include "reports/training_curves.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>
#include <opencv2/imgcodecs.hpp>

#include "reports/plot.h"

namespace gear::reports {
namespace {

namespace fs = std::filesystem;

std::string tmp_dir(const std::string& name) {
  const fs::path p = fs::path(GEAR_BINARY_DIR) / ("training_curves_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

// a log shaped like gear train's: hover learns, flip has no episodes in early rows
std::string write_log(const std::string& dir, const std::string& name, double offset) {
  const std::string path = dir + "/" + name;
  std::ofstream out(path);
  out << "iteration,steps,wall_s,sps,policy_loss,value_loss,kl,action_std,lr";
  for (const char* t : {"hover", "flip", "roll", "rotate"}) out << "," << t << "_return," << t << "_success";
  out << "\n";
  for (int i = 1; i <= 60; ++i) {
    out << i << "," << i * 65536 << "," << i * 1.3 << ",50000,-0.01,0.5,0.01,0.6,0.0003";
    const double p = i / 60.0;
    out << "," << 100 * p + offset << "," << p;
    if (i < 5) out << ",nan,nan";
    else out << "," << 50 * p << "," << 0.5 * p;
    out << "," << 30 * p << "," << 0.2 * p << "," << 80 * p << "," << 0.9 * p << "\n";
  }
  return path;
}

int count_colour(const cv::Mat& img, plot::Color c, int tol = 40) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - c[0]) + std::abs(p[1] - c[1]) + std::abs(p[2] - c[2]) < tol) ++n;
    }
  return n;
}

TEST(TrainingCurves, ReadsLogWithNan) {
  const std::string dir = tmp_dir("read");
  const TrainingLog log = read_training_log(write_log(dir, "a.csv", 0));
  ASSERT_EQ(log.rows.size(), 60u);
  EXPECT_GE(log.column("flip_return"), 0);
  EXPECT_EQ(log.column("nope"), -1);
  EXPECT_TRUE(std::isnan(log.values("flip_return")[0]));
  EXPECT_DOUBLE_EQ(log.values("steps")[1], 2 * 65536);
  EXPECT_THROW(log.values("nope"), std::runtime_error);
}

TEST(TrainingCurves, MalformedRowNamesFileAndLine) {
  const std::string dir = tmp_dir("bad");
  const std::string path = dir + "/bad.csv";
  std::ofstream(path) << "steps,wall_s\n1,2\n3,x4\n";
  try {
    read_training_log(path);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":3"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "steps,wall_s\n1,2,3\n";
  EXPECT_THROW(read_training_log(path), std::runtime_error);
}

TEST(TrainingCurves, WritesFivePngsWithTaskCurves) {
  const std::string dir = tmp_dir("one");
  const std::string log = write_log(dir, "a.csv", 0);
  const auto files = write_training_curves({log}, dir + "/curves", "test");
  ASSERT_EQ(files.size(), 5u);
  for (const auto& f : files) {
    const cv::Mat img = cv::imread(f);
    ASSERT_FALSE(img.empty()) << f;
  }
  const cv::Mat ret = cv::imread(dir + "/curves/return_vs_steps.png");
  for (int k = 0; k < 4; ++k) EXPECT_GT(count_colour(ret, plot::palette(k)), 200) << "task " << k;
  EXPECT_TRUE(fs::exists(dir + "/curves/success_vs_wall.png"));
}

TEST(TrainingCurves, TwoLogsDrawABand) {
  const std::string dir = tmp_dir("two");
  const std::string a = write_log(dir, "a.csv", 0), b = write_log(dir, "b.csv", 20);
  write_training_curves({a}, dir + "/single", "");
  write_training_curves({a, b}, dir + "/pair", "");
  const cv::Mat single = cv::imread(dir + "/single/return_vs_steps.png");
  const cv::Mat pair = cv::imread(dir + "/pair/return_vs_steps.png");
  // the band is a pale tint of the line colour: many more non-white pixels with two logs
  auto inked = [](const cv::Mat& m) {
    int n = 0;
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x) {
        const cv::Vec3b p = m.at<cv::Vec3b>(y, x);
        if (p[0] + p[1] + p[2] < 3 * 250) ++n;
      }
    return n;
  };
  EXPECT_GT(inked(pair), inked(single) + 5000);
}

// steps and wall_s are the x axes: a nan, a negative value or a step back is refused,
// naming the file, the row and the column, before anything is written
TEST(TrainingCurves, BadAxisValuesAreRefusedWritingNothing) {
  const std::string dir = tmp_dir("axis");
  for (const auto& [rows, says] : std::vector<std::pair<std::string, std::string>>{
           {"1,100,1.0\n2,nan,2.0\n", "data row 2: steps = nan, expected a finite number >= 0"},
           {"1,100,1.0\n2,-5,2.0\n", "data row 2: steps = -5.000000, expected"},
           {"1,100,1.0\n2,50,2.0\n", "data row 2: steps = 50.000000 is below the row before"},
           {"1,100,3.0\n2,200,2.0\n", "data row 2: wall_s = 2.000000 is below the row before"}}) {
    const std::string path = dir + "/a.csv";
    std::ofstream(path) << "iteration,steps,wall_s\n" << rows;
    try {
      write_training_curves({path}, dir + "/curves", "");
      ADD_FAILURE() << rows;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": " + says), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir + "/curves"));
  }
}

// a cell no run writes: an infinity, or a success rate outside [0, 1]
TEST(TrainingCurves, ValuesNoRunWritesAreRefusedWritingNothing) {
  const std::string dir = tmp_dir("values");
  const std::string head = "iteration,steps,wall_s,hover_return,hover_success,flip_return,flip_success,"
                           "roll_return,roll_success,rotate_return,rotate_success\n";
  for (const auto& [row, says] : std::vector<std::pair<std::string, std::string>>{
           {"1,100,1.0,inf,0.5,1,0.5,1,0.5,1,0.5\n", ":2: \"inf\" is not a finite number"},
           {"1,100,1.0,1,5,1,0.5,1,0.5,1,0.5\n", ": data row 1: hover_success = 5.000000, expected a rate in [0, 1]"},
           {"1,100,1.0,1,0.5,1,0.5,1,-0.1,1,0.5\n", ": data row 1: roll_success = -0.100000, expected a rate"}}) {
    const std::string path = dir + "/v.csv";
    std::ofstream(path) << head << row;
    try {
      write_training_curves({path}, dir + "/curves", "");
      ADD_FAILURE() << row;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path + says), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir + "/curves"));
  }
  // the same log with good cells draws
  std::ofstream(dir + "/v.csv") << head << "1,100,1.0,1,0.5,1,0.5,1,nan,1,0.5\n";
  EXPECT_EQ(write_training_curves({dir + "/v.csv"}, dir + "/curves", "").size(), 5u);
}

TEST(TrainingCurves, MissingColumnWritesNothing) {
  const std::string dir = tmp_dir("missing");
  const std::string path = dir + "/m.csv";
  std::ofstream(path) << "iteration,hover_return\n1,2\n";
  EXPECT_THROW(write_training_curves({path}, dir + "/curves", ""), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir + "/curves"));
}

}  // namespace
}  // namespace gear::reports
