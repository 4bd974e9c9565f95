// OpenCV rendering of the plotting layer: limits, ticks, grid, items, legend, labels.
#include "reports/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace gear::reports::plot {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.45, kLabelScale = 0.52, kTitleScale = 0.6;

cv::Size text_size(const std::string& s, double scale, int thickness = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &base);
}

void put(cv::Mat& img, const std::string& s, cv::Point at, double scale, Color c, int th = 1) {
  cv::putText(img, s, at, kFont, scale, c, th, cv::LINE_AA);
}

// vertical text reading bottom to top, centred on `centre`
void put_vertical(cv::Mat& img, const std::string& s, cv::Point centre, double scale) {
  const cv::Size sz = text_size(s, scale);
  cv::Mat tile(sz.height + 8, sz.width + 4, img.type(), cv::Scalar(255, 255, 255));
  put(tile, s, {2, sz.height + 2}, scale, kBlack);
  cv::Mat rot;
  cv::rotate(tile, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect dst(centre.x - rot.cols / 2, centre.y - rot.rows / 2, rot.cols, rot.rows);
  dst &= cv::Rect(0, 0, img.cols, img.rows);
  if (dst.area() == 0) return;
  cv::Mat src = rot(cv::Rect(dst.x - (centre.x - rot.cols / 2), dst.y - (centre.y - rot.rows / 2),
                             dst.width, dst.height));
  cv::Mat roi = img(dst);
  cv::min(roi, src, roi);  // dark text over whatever is there
}

// 1, 2, 2.5, 5 × 10^k step giving about `target` intervals
double nice_step(double range, int target) {
  const double raw = range / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10 * mag;
}


std::vector<double> ticks(double lo, double hi, double step) {
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
    t.push_back(v);
  return t;
}

struct Mapping {
  double x0, x1, y0, y1;  // data limits
  int w, h;               // plot area in px
  cv::Point operator()(double x, double y) const {
    return {static_cast<int>(std::lround((x - x0) / (x1 - x0) * (w - 1))),
            static_cast<int>(std::lround((h - 1) - (y - y0) / (y1 - y0) * (h - 1)))};
  }
};

bool finite(double a, double b) { return std::isfinite(a) && std::isfinite(b); }

void dashed_polyline(cv::Mat& img, const std::vector<cv::Point>& pts, const Style& s) {
  const double on = s.line == LineStyle::dashed ? 9 : 2, off = s.line == LineStyle::dashed ? 6 : 4;
  double phase = 0;  // distance into the current on+off period
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const cv::Point2d a = pts[i - 1], b = pts[i];
    const double len = cv::norm(b - a);
    double d = 0;
    while (d < len) {
      const bool drawing = phase < on;
      const double left = drawing ? on - phase : on + off - phase;
      const double seg = std::min(left, len - d);
      if (drawing) {
        const cv::Point2d p = a + (b - a) * (d / len), q = a + (b - a) * ((d + seg) / len);
        cv::line(img, p, q, s.color, s.thickness, cv::LINE_AA);
      }
      d += seg;
      phase += seg;
      if (phase >= on + off) phase = 0;
    }
  }
}

void stroke(cv::Mat& img, const std::vector<cv::Point>& pts, const Style& s) {
  if (pts.size() < 2) return;
  if (s.line == LineStyle::solid)
    cv::polylines(img, pts, false, s.color, s.thickness, cv::LINE_AA);
  else
    dashed_polyline(img, pts, s);
}

void marker(cv::Mat& img, cv::Point p, const Style& s) {
  const int r = s.marker_size;
  switch (s.marker) {
    case Marker::none: break;
    case Marker::circle: cv::circle(img, p, r, s.color, cv::FILLED, cv::LINE_AA); break;
    case Marker::square: cv::rectangle(img, p - cv::Point(r, r), p + cv::Point(r, r), s.color, cv::FILLED); break;
    case Marker::cross:
      cv::line(img, p - cv::Point(r, r), p + cv::Point(r, r), s.color, 2, cv::LINE_AA);
      cv::line(img, p - cv::Point(r, -r), p + cv::Point(r, -r), s.color, 2, cv::LINE_AA);
      break;
  }
}

void blend_fill(cv::Mat& img, const std::vector<cv::Point>& poly, Color c, double alpha) {
  cv::Mat overlay = img.clone();
  cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{poly}, c, cv::LINE_AA);
  cv::addWeighted(overlay, alpha, img, 1 - alpha, 0, img);
}

}  // namespace

std::string tick_text(double v, double step) {
  // engineering form from steps of 1000 up: 150M, not 150000000
  const char* suffix = "";
  if (step >= 1000) {
    for (const auto& [unit, name] : {std::pair{1e9, "G"}, std::pair{1e6, "M"}, std::pair{1e3, "k"}})
      if (unit <= 10 * step) {
        v /= unit;
        step /= unit;
        suffix = name;
        break;
      }
  }
  int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  if (std::abs(step / std::pow(10.0, -decimals) - 2.5) < 1e-6) ++decimals;  // 0.25, 2.5
  if (std::abs(v) < step * 1e-9) v = 0;                                   // no "-0"
  if (v == 0 && *suffix) return "0";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f%s", decimals, v, suffix);
  return buf;
}

Color palette(int i) {
  static const Color kTab10[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},  {40, 39, 214},
                                 {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127},
                                 {34, 189, 188},  {207, 190, 23}};
  return kTab10[((i % 10) + 10) % 10];
}

Style curve_style(int i, int thickness) {
  static const LineStyle kLines[] = {LineStyle::solid, LineStyle::dashed, LineStyle::dotted};
  static const Marker kMarkers[] = {Marker::circle, Marker::square, Marker::cross};
  const int cycle = ((i / 10) % 3 + 3) % 3;
  return {palette(i), thickness, kLines[cycle], kMarkers[cycle], 4};
}

constexpr int kLegendRow = 20;  // px per legend entry
int legend_height(int n) { return 8 + kLegendRow * n; }

void Axes::line(std::vector<double> x, std::vector<double> y, Style style, std::string label) {
  items_.push_back({Kind::line, std::move(x), std::move(y), {}, {}, style, 1, std::move(label)});
}
void Axes::points(std::vector<double> x, std::vector<double> y, Style style, std::string label) {
  if (style.marker == Marker::none) style.marker = Marker::circle;
  items_.push_back({Kind::points, std::move(x), std::move(y), {}, {}, style, 1, std::move(label)});
}
void Axes::errorbar(std::vector<double> x, std::vector<double> y, std::vector<double> lo,
                    std::vector<double> hi, Style style, std::string label) {
  items_.push_back({Kind::errorbar, std::move(x), std::move(y), std::move(lo), std::move(hi),
                    style, 1, std::move(label)});
}
void Axes::span_x(double x0, double x1, Color color, double alpha, std::string label) {
  Style s;
  s.color = color;
  items_.push_back({Kind::span, {x0, x1}, {}, {}, {}, s, alpha, std::move(label)});
}
void Axes::band(std::vector<double> x, std::vector<double> lo, std::vector<double> hi,
                Color color, double alpha, std::string label) {
  Style s;
  s.color = color;
  items_.push_back({Kind::band, std::move(x), {}, std::move(lo), std::move(hi), s, alpha,
                    std::move(label)});
}
void Axes::hline(double y, Style style, std::string label) {
  items_.push_back({Kind::hline, {}, {y}, {}, {}, style, 1, std::move(label)});
}

void Axes::draw(cv::Mat& img, cv::Rect area) const {
  // --- data limits ---
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto grow_x = [&](double v) { if (std::isfinite(v)) { x0 = std::min(x0, v); x1 = std::max(x1, v); } };
  auto grow_y = [&](double v) { if (std::isfinite(v)) { y0 = std::min(y0, v); y1 = std::max(y1, v); } };
  for (const auto& it : items_) {
    for (double v : it.x) grow_x(v);
    if (it.kind != Kind::span)
      for (double v : it.y) grow_y(v);
    for (double v : it.lo) grow_y(v);
    for (double v : it.hi) grow_y(v);
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (!std::isfinite(y0)) y0 = 0, y1 = 1;
  auto pad = [](double& lo, double& hi) {
    const double r = hi - lo;
    if (r <= 1e-12 * std::max(1.0, std::abs(lo))) {
      const double d = std::max(0.5, 0.1 * std::abs(lo));
      lo -= d, hi += d;
    } else {
      lo -= 0.05 * r, hi += 0.05 * r;
    }
  };
  pad(x0, x1);
  pad(y0, y1);
  if (xlim_) x0 = (*xlim_)[0], x1 = (*xlim_)[1];
  if (ylim_) y0 = (*ylim_)[0], y1 = (*ylim_)[1];

  // --- legend entries and box size (the layout needs them for outside_right) ---
  std::vector<const Item*> entries;
  for (const auto& it : items_)
    if (!it.label.empty()) entries.push_back(&it);
  int tw = 0;
  for (const auto* e : entries) tw = std::max(tw, text_size(e->label, kTickScale).width);
  const int row = kLegendRow, sample = 30;
  const cv::Size box(sample + 18 + tw, legend_height(static_cast<int>(entries.size())));
  // beside the axes only while the box takes at most a third of the width (very long
  // labels fall back to the best corner, or to no legend, rather than squeezing the plot)
  const bool outside =
      legend_ == Corner::outside_right && !entries.empty() && box.width <= area.width / 3;

  // --- layout: title on top, y ticks + label left, x ticks + label below ---
  const int top = title_.empty() ? 10 : 34;
  const int left = 62 + (ylabel_.empty() ? 0 : 24);
  const int bottom = 30 + (xlabel_.empty() ? 0 : 24);
  const int right = 14 + (outside ? box.width + 4 : 0);
  cv::Rect pr(area.x + left, area.y + top, area.width - left - right, area.height - top - bottom);
  if (pr.width < 20 || pr.height < 20) throw std::invalid_argument("plot: area too small");

  if (equal_) {
    // widen the tighter axis so one data unit spans the same pixels on both
    const double sx = (x1 - x0) / pr.width, sy = (y1 - y0) / pr.height;
    if (sx > sy) {
      const double c = 0.5 * (y0 + y1), half = 0.5 * sx * pr.height;
      y0 = c - half, y1 = c + half;
    } else {
      const double c = 0.5 * (x0 + x1), half = 0.5 * sy * pr.width;
      x0 = c - half, x1 = c + half;
    }
  }
  const Mapping map{x0, x1, y0, y1, pr.width, pr.height};
  cv::Mat plot = img(pr);
  plot.setTo(cv::Scalar(255, 255, 255));

  // --- spans and bands under everything ---
  for (const auto& it : items_) {
    if (it.kind == Kind::span) {
      const cv::Point a = map(it.x[0], y1), b = map(it.x[1], y0);
      blend_fill(plot, {{a.x, 0}, {b.x, 0}, {b.x, pr.height - 1}, {a.x, pr.height - 1}},
                 it.style.color, it.alpha);
    } else if (it.kind == Kind::band) {
      std::vector<cv::Point> poly;
      for (std::size_t i = 0; i < it.x.size(); ++i)
        if (finite(it.x[i], it.hi[i])) poly.push_back(map(it.x[i], it.hi[i]));
      for (std::size_t i = it.x.size(); i-- > 0;)
        if (finite(it.x[i], it.lo[i])) poly.push_back(map(it.x[i], it.lo[i]));
      if (poly.size() >= 3) blend_fill(plot, poly, it.style.color, it.alpha);
    }
  }

  // --- grid and ticks ---
  const double xs = nice_step(x1 - x0, std::max(4, pr.width / 90));
  const double ys = nice_step(y1 - y0, std::max(4, pr.height / 50));
  const auto xt = ticks(x0, x1, xs), yt = ticks(y0, y1, ys);
  for (double v : xt) {
    const int px = map(v, y0).x;
    cv::line(plot, {px, 0}, {px, pr.height - 1}, kLightGray, 1);
  }
  for (double v : yt) {
    const int py = map(x0, v).y;
    cv::line(plot, {0, py}, {pr.width - 1, py}, kLightGray, 1);
  }

  // --- items ---
  for (const auto& it : items_) {
    switch (it.kind) {
      case Kind::line: {
        std::vector<cv::Point> run;
        for (std::size_t i = 0; i <= it.x.size(); ++i) {
          if (i < it.x.size() && finite(it.x[i], it.y[i])) {
            run.push_back(map(it.x[i], it.y[i]));
            continue;
          }
          stroke(plot, run, it.style);
          run.clear();
        }
        if (it.style.marker != Marker::none)
          for (std::size_t i = 0; i < it.x.size(); ++i)
            if (finite(it.x[i], it.y[i])) marker(plot, map(it.x[i], it.y[i]), it.style);
        break;
      }
      case Kind::points:
        for (std::size_t i = 0; i < it.x.size(); ++i)
          if (finite(it.x[i], it.y[i])) marker(plot, map(it.x[i], it.y[i]), it.style);
        break;
      case Kind::errorbar:
        for (std::size_t i = 0; i < it.x.size(); ++i) {
          if (!finite(it.x[i], it.y[i])) continue;
          const cv::Point lo = map(it.x[i], it.lo[i]), hi = map(it.x[i], it.hi[i]);
          cv::line(plot, lo, hi, it.style.color, 1, cv::LINE_AA);
          cv::line(plot, lo - cv::Point(4, 0), lo + cv::Point(4, 0), it.style.color, 1, cv::LINE_AA);
          cv::line(plot, hi - cv::Point(4, 0), hi + cv::Point(4, 0), it.style.color, 1, cv::LINE_AA);
          Style m = it.style;
          if (m.marker == Marker::none) m.marker = Marker::circle;
          marker(plot, map(it.x[i], it.y[i]), m);
        }
        break;
      case Kind::hline: {
        const int py = map(x0, it.y[0]).y;
        stroke(plot, {{0, py}, {pr.width - 1, py}}, it.style);
        break;
      }
      case Kind::span:
      case Kind::band: break;
    }
  }

  // --- frame, tick labels, axis labels, title ---
  cv::rectangle(img, pr, kBlack, 1);
  for (double v : xt) {
    const int px = pr.x + map(v, y0).x;
    cv::line(img, {px, pr.br().y}, {px, pr.br().y + 5}, kBlack, 1);
    const std::string s = tick_text(v, xs);
    const cv::Size sz = text_size(s, kTickScale);
    put(img, s, {px - sz.width / 2, pr.br().y + 8 + sz.height}, kTickScale, kBlack);
  }
  for (double v : yt) {
    const int py = pr.y + map(x0, v).y;
    cv::line(img, {pr.x - 5, py}, {pr.x, py}, kBlack, 1);
    const std::string s = tick_text(v, ys);
    const cv::Size sz = text_size(s, kTickScale);
    put(img, s, {pr.x - 8 - sz.width, py + sz.height / 2}, kTickScale, kBlack);
  }
  if (!xlabel_.empty()) {
    const cv::Size sz = text_size(xlabel_, kLabelScale);
    put(img, xlabel_, {pr.x + pr.width / 2 - sz.width / 2, pr.br().y + 28 + sz.height},
        kLabelScale, kBlack);
  }
  if (!ylabel_.empty()) put_vertical(img, ylabel_, {area.x + 14, pr.y + pr.height / 2}, kLabelScale);
  if (!title_.empty()) {
    const cv::Size sz = text_size(title_, kTitleScale);
    put(img, title_, {pr.x + pr.width / 2 - sz.width / 2, area.y + 10 + sz.height}, kTitleScale,
        kBlack);
  }

  // --- legend ---
  if (legend_ == Corner::none || entries.empty()) return;
  auto origin = [&](Corner c) {
    if (c == Corner::outside_right) return cv::Point(pr.br().x + 10, pr.y);
    const bool is_right = c == Corner::top_right || c == Corner::bottom_right;
    const bool is_top = c == Corner::top_right || c == Corner::top_left;
    return cv::Point(is_right ? pr.br().x - box.width - 8 : pr.x + 8,
                     is_top ? pr.y + 8 : pr.br().y - box.height - 8);
  };
  Corner corner = legend_ == Corner::outside_right && !outside ? Corner::best : legend_;
  if (corner == Corner::best) {
    // count the data points each candidate box would hide; first minimum wins
    std::size_t best_hidden = std::numeric_limits<std::size_t>::max();
    for (Corner c : {Corner::top_right, Corner::top_left, Corner::bottom_right, Corner::bottom_left}) {
      const cv::Rect cand(origin(c) - pr.tl(), box);
      std::size_t hidden = 0;
      for (const auto& it : items_)
        if (it.kind == Kind::line || it.kind == Kind::points || it.kind == Kind::errorbar)
          for (std::size_t i = 0; i < it.x.size(); ++i)
            if (finite(it.x[i], it.y[i]) && cand.contains(map(it.x[i], it.y[i]))) ++hidden;
      if (hidden < best_hidden) best_hidden = hidden, corner = c;
    }
  }
  const cv::Point o = origin(corner);
  const cv::Rect lr(o, box);
  // a box that does not fit the figure is left out (outside_right: the caller sizes the
  // figure for its entries, see legend_height)
  if ((lr & cv::Rect(0, 0, img.cols, img.rows)) != lr) return;
  {
    cv::Mat roi = img(lr);
    cv::Mat white(roi.size(), roi.type(), cv::Scalar(255, 255, 255));
    cv::addWeighted(white, 0.88, roi, 0.12, 0, roi);
  }
  cv::rectangle(img, lr, kGray, 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Item& e = *entries[i];
    const int cy = o.y + 4 + row * static_cast<int>(i) + row / 2;
    const cv::Point a(o.x + 6, cy), b(o.x + 6 + sample, cy);
    if (e.kind == Kind::span || e.kind == Kind::band) {
      blend_fill(img, {{a.x, cy - 6}, {b.x, cy - 6}, {b.x, cy + 6}, {a.x, cy + 6}}, e.style.color,
                 std::max(e.alpha, 0.35));
    } else if (e.kind == Kind::points) {
      marker(img, (a + b) / 2, e.style);
    } else {
      Style s = e.style;
      stroke(img, {a, b}, s);
      if (s.marker != Marker::none || e.kind == Kind::errorbar) {
        if (s.marker == Marker::none) s.marker = Marker::circle;
        marker(img, (a + b) / 2, s);
      }
    }
    put(img, e.label, {b.x + 8, cy + 5}, kTickScale, kBlack);
  }
}

cv::Mat figure(int width, int height) {
  return cv::Mat(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
}

void suptitle(cv::Mat& img, const std::string& s, int y) {
  const cv::Size sz = text_size(s, 0.7, 2);
  put(img, s, {img.cols / 2 - sz.width / 2, y}, 0.7, kBlack, 2);
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale, Color color) {
  put(img, s, at, scale, color);
}

void save_png(const cv::Mat& img, const std::string& path) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": cannot write PNG: " + e.what());
  }
  if (!ok) throw std::runtime_error(path + ": cannot write PNG");
}

}  // namespace gear::reports::plot
