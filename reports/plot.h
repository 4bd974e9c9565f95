// A small retained-mode 2-D plotting layer on OpenCV for the report figures (PNG,
// offscreen): axes with nice ticks, grid, labels and legend; lines (solid / dashed),
// markers, error bars, shaded x-spans and bands (fill-between, e.g. 95 % CI). Add the
// data to an Axes, then draw() it into a rectangle of a figure image. Internal to
// reports/ (only reports/ includes OpenCV).
#pragma once
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace gear::reports::plot {

using Color = cv::Scalar;  // BGR
// the tab10 palette, cycled
Color palette(int i);
// height in pixels of a legend box of n entries (to size a figure for Corner::outside_right)
int legend_height(int n);
inline const Color kBlack{0, 0, 0}, kGray{128, 128, 128}, kLightGray{225, 225, 225};

enum class LineStyle { solid, dashed, dotted };
enum class Marker { none, circle, cross, square };
// best: the corner whose legend box covers the fewest data points; outside_right: beside
// the axes, which give up the legend's width (for many entries: it hides no data); a box
// wider than a third of the area falls back to best
enum class Corner { top_right, top_left, bottom_right, bottom_left, best, outside_right, none };

struct Style {
  Color color = kBlack;
  int thickness = 2;
  LineStyle line = LineStyle::solid;
  Marker marker = Marker::none;
  int marker_size = 4;  // px (radius / half-width)
};
// the i-th of many curves: palette(i), with the line (solid, dashed, dotted) and marker
// (circle, square, cross) changing with each cycle of ten, so curves 0 and 10 differ
Style curve_style(int i, int thickness = 2);

class Axes {
 public:
  // a polyline through the points (non-finite points break it); label "" = no legend entry
  void line(std::vector<double> x, std::vector<double> y, Style style, std::string label = "");
  // single markers (no connecting line)
  void points(std::vector<double> x, std::vector<double> y, Style style, std::string label = "");
  // vertical error bars from lo to hi around y, with a marker at y
  void errorbar(std::vector<double> x, std::vector<double> y, std::vector<double> lo,
                std::vector<double> hi, Style style, std::string label = "");
  // shaded vertical strip x0 ≤ x ≤ x1 over the full height
  void span_x(double x0, double x1, Color color, double alpha, std::string label = "");
  // shaded band between lo(x) and hi(x)
  void band(std::vector<double> x, std::vector<double> lo, std::vector<double> hi, Color color,
            double alpha, std::string label = "");
  // horizontal reference line at y over the full width
  void hline(double y, Style style, std::string label = "");

  void title(std::string s) { title_ = std::move(s); }
  void xlabel(std::string s) { xlabel_ = std::move(s); }
  void ylabel(std::string s) { ylabel_ = std::move(s); }
  void xlim(double lo, double hi) { xlim_ = cv::Vec2d(lo, hi); }
  void ylim(double lo, double hi) { ylim_ = cv::Vec2d(lo, hi); }
  // same metres per pixel on both axes (trajectory projections)
  void equal_aspect(bool on = true) { equal_ = on; }
  void legend(Corner c) { legend_ = c; }

  // render into area of img (area includes room for ticks, labels and title)
  void draw(cv::Mat& img, cv::Rect area) const;

 private:
  enum class Kind { line, points, errorbar, span, band, hline };
  struct Item {
    Kind kind;
    std::vector<double> x, y, lo, hi;
    Style style;
    double alpha = 1;
    std::string label;
  };
  std::vector<Item> items_;
  std::string title_, xlabel_, ylabel_;
  std::optional<cv::Vec2d> xlim_, ylim_;
  bool equal_ = false;
  Corner legend_ = Corner::best;
};

// white canvas
cv::Mat figure(int width, int height);

// a tick label for value v on an axis ticked every step: as many decimals as the step
// needs; from steps of 1000 up in engineering form (2.5M, 150M, 1.5k)
std::string tick_text(double v, double step);
// centred text at the top of a figure
void suptitle(cv::Mat& img, const std::string& text, int y = 26);
// left-aligned text, baseline at (x, y)
void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.5,
          Color color = kBlack);
// PNG; throws std::runtime_error naming the path when OpenCV cannot write it
void save_png(const cv::Mat& img, const std::string& path);

}  // namespace gear::reports::plot
