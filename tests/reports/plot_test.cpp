// Tests reports/plot.cpp by pixels: lines land where the data maps, spans tint their
// strip only, equal aspect keeps a circle round, and unwritable paths fail loudly.
#include "reports/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace gear::reports::plot {
namespace {

// count of pixels close to colour c inside r
int count_colour(const cv::Mat& img, const cv::Rect& r, Color c, int tol = 40) {
  int n = 0;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - c[0]) + std::abs(p[1] - c[1]) + std::abs(p[2] - c[2]) < tol) ++n;
    }
  return n;
}

// tick labels: decimals from the step, engineering form for large steps
TEST(Plot, TickLabelsInEngineeringForm) {
  EXPECT_EQ(tick_text(150e6, 50e6), "150M");
  EXPECT_EQ(tick_text(2.5e6, 2.5e6), "2.5M");
  EXPECT_EQ(tick_text(1.5e6, 5e5), "1.5M");
  EXPECT_EQ(tick_text(3000, 1000), "3k");
  EXPECT_EQ(tick_text(2e9, 1e9), "2G");
  EXPECT_EQ(tick_text(800, 200), "800");
  EXPECT_EQ(tick_text(0.25, 0.25), "0.25");
  EXPECT_EQ(tick_text(-1e-12, 0.5), "0.0");
  EXPECT_EQ(tick_text(0, 5e6), "0");
}

TEST(Plot, DiagonalLineRisesLeftToRight) {
  cv::Mat img = figure(400, 300);
  Axes ax;
  const Color red{0, 0, 255};
  ax.line({0, 1}, {0, 1}, {red, 2}, "diag");
  ax.xlim(0, 1);
  ax.ylim(0, 1);
  ax.legend(Corner::none);
  ax.draw(img, cv::Rect(0, 0, 400, 300));
  // the plot area spans most of the figure; the line passes bottom-left to top-right
  const int bl = count_colour(img, cv::Rect(60, 180, 120, 70), red);
  const int tr = count_colour(img, cv::Rect(250, 20, 130, 80), red);
  const int tl = count_colour(img, cv::Rect(60, 20, 120, 80), red);
  EXPECT_GT(bl, 20);
  EXPECT_GT(tr, 20);
  EXPECT_EQ(tl, 0);
}

TEST(Plot, SpanTintsOnlyItsStrip) {
  cv::Mat img = figure(400, 300);
  Axes ax;
  const Color green{0, 200, 0};
  ax.line({0, 10}, {0, 0}, {kBlack, 1});
  ax.span_x(4, 6, green, 1.0);
  ax.xlim(0, 10);
  ax.ylim(-1, 1);
  ax.legend(Corner::none);
  ax.draw(img, cv::Rect(0, 0, 400, 300));
  // the plot area is x in [62, 386): x = 5 maps near its middle, x = 1 near the left
  EXPECT_GT(count_colour(img, cv::Rect(215, 100, 10, 10), green), 50);
  EXPECT_EQ(count_colour(img, cv::Rect(80, 100, 10, 10), green), 0);
}

TEST(Plot, EqualAspectKeepsCirclesRound) {
  cv::Mat img = figure(600, 300);
  Axes ax;
  std::vector<double> x, y;
  for (int i = 0; i <= 200; ++i) {
    x.push_back(std::cos(0.0314159 * i));
    y.push_back(std::sin(0.0314159 * i));
  }
  const Color blue{255, 0, 0};
  ax.line(x, y, {blue, 1});
  ax.equal_aspect();
  ax.legend(Corner::none);
  ax.draw(img, cv::Rect(0, 0, 600, 300));
  cv::Mat mask;
  cv::inRange(img, cv::Scalar(200, 0, 0), cv::Scalar(255, 90, 90), mask);
  const cv::Rect box = cv::boundingRect(mask);
  ASSERT_GT(box.height, 100);
  EXPECT_NEAR(double(box.width) / box.height, 1.0, 0.05);
}

// many entries: beside the axes (the legend's black text starts in the right 300 px),
// every entry drawn (none dropped for want of room)
TEST(Plot, LegendOutsideRightHoldsManyEntries) {
  const int n = 25, width = 1200, height = legend_height(n) + 100;
  cv::Mat img = figure(width, height);
  Axes ax;
  for (int i = 0; i < n; ++i)
    ax.line({0, 1}, {0.02 * i, 0.02 * i}, curve_style(i), "policy " + std::to_string(i));
  ax.xlim(0, 1);
  ax.ylim(0, 1);
  ax.legend(Corner::outside_right);
  ax.draw(img, cv::Rect(0, 0, width, height));
  // the legend's text is black; the first column right of the middle that holds it (the
  // tick labels are on the left)
  int first_black_col = width;
  for (int x = width / 2; x < width; ++x)
    if (count_colour(img, cv::Rect(x, 40, 1, height - 140), kBlack, 60) > 3) {
      first_black_col = x;
      break;
    }
  EXPECT_GT(first_black_col, width - 300);  // beside the axes, not over them
  // the last entry (row n - 1) is drawn: its sample line in curve_style(24)'s colour
  const int last_row_y = 34 + 4 + 20 * (n - 1) + 10;
  EXPECT_GT(count_colour(img, cv::Rect(first_black_col - 60, last_row_y - 6, 60, 12),
                         curve_style(n - 1).color, 30),
            5);
  // curves 0 and 10 share a colour but not a line style
  EXPECT_EQ(curve_style(0).color, curve_style(10).color);
  EXPECT_NE(curve_style(0).line, curve_style(10).line);
  EXPECT_NE(curve_style(0).marker, curve_style(10).marker);
}

// a label too long to sit beside the axes: the plot keeps its width (no throw for an area
// squeezed below 20 px) and the legend falls back to a corner
TEST(Plot, OverlongLegendFallsBackToACorner) {
  cv::Mat img = figure(600, 300);
  Axes ax;
  const Color red{0, 0, 255};
  ax.line({0, 1}, {0, 1}, {red, 2}, std::string(300, 'x'));
  ax.xlim(0, 1);
  ax.ylim(0, 1);
  ax.legend(Corner::outside_right);
  EXPECT_NO_THROW(ax.draw(img, cv::Rect(0, 0, 600, 300)));
  EXPECT_GT(count_colour(img, cv::Rect(450, 20, 130, 60), red), 20);  // the line reaches the top right
}

TEST(Plot, UnwritablePathThrows) {
  EXPECT_THROW(save_png(figure(10, 10), "/nonexistent-dir/x.png"), std::runtime_error);
}

}  // namespace
}  // namespace gear::reports::plot
