// Training-curve figures (reports/training_curves.h) on the reports/plot layer.
#include "reports/training_curves.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "reports/plot.h"

namespace gear::reports {

namespace {

namespace fs = std::filesystem;

const char* const kTasks[] = {"hover", "flip", "roll", "rotate"};

// two-sided 95 % Student t quantile for n − 1 degrees of freedom
double t95(int n) {
  static const double q[] = {0, 12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262,
                             2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093};
  const int dof = n - 1;
  if (dof < 1) return 0;
  return dof < 20 ? q[dof] : 1.96 + 2.4 / dof;
}

// centred moving average that skips NaN (a row where a task had no episode)
std::vector<double> smooth(const std::vector<double>& y, int window) {
  if (window <= 1) return y;
  const int h = window / 2, n = static_cast<int>(y.size());
  std::vector<double> out(y.size(), NAN);
  for (int i = 0; i < n; ++i) {
    double s = 0;
    int c = 0;
    for (int j = std::max(0, i - h); j <= std::min(n - 1, i + h); ++j) {
      if (std::isfinite(y[j])) s += y[j], ++c;
    }
    if (c > 0) out[i] = s / c;
  }
  return out;
}

// mean and CI over logs, by row index (up to the shortest log)
struct Series {
  std::vector<double> x, mean, lo, hi;
};
Series across(const std::vector<TrainingLog>& logs, const std::string& xcol, const std::string& ycol, int window) {
  std::size_t n = logs.front().rows.size();
  for (const auto& l : logs) n = std::min(n, l.rows.size());
  std::vector<std::vector<double>> ys;
  std::vector<double> xs(n, 0.0);
  for (const auto& l : logs) {
    const std::vector<double> x = l.values(xcol);
    std::vector<double> y = smooth(l.values(ycol), window);
    y.resize(n);
    ys.push_back(y);
    for (std::size_t i = 0; i < n; ++i) xs[i] += x[i] / double(logs.size());
  }
  Series s;
  s.x = xs;
  s.mean.assign(n, NAN);
  s.lo.assign(n, NAN);
  s.hi.assign(n, NAN);
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0, sum2 = 0;
    int c = 0;
    for (const auto& y : ys) {
      if (std::isfinite(y[i])) sum += y[i], sum2 += y[i] * y[i], ++c;
    }
    if (c == 0) continue;
    const double m = sum / c;
    s.mean[i] = m;
    if (c > 1) {
      const double sd = std::sqrt(std::max(0.0, (sum2 - c * m * m) / (c - 1)));
      const double half = t95(c) * sd / std::sqrt(double(c));
      s.lo[i] = m - half;
      s.hi[i] = m + half;
    }
  }
  return s;
}

bool any_finite(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

int window_for(const std::vector<TrainingLog>& logs) {
  const int rows = static_cast<int>(logs.front().rows.size());
  return std::max(1, rows / 40) | 1;
}

std::string task_figure(const std::vector<TrainingLog>& logs, const std::string& metric, const std::string& xcol,
                        const std::string& out_dir, const std::string& title) {
  const int window = window_for(logs);
  plot::Axes ax;
  int drawn = 0;
  for (int k = 0; k < 4; ++k) {
    const std::string col = std::string(kTasks[k]) + "_" + metric;
    if (logs.front().column(col) < 0) continue;
    const Series s = across(logs, xcol, col, window);
    if (!any_finite(s.mean)) continue;
    std::vector<double> x = s.x, y = s.mean;
    if (metric == "success") {
      for (double& v : y) v *= 100.0;
    }
    if (logs.size() > 1) {
      std::vector<double> lo = s.lo, hi = s.hi;
      if (metric == "success") {
        for (double& v : lo) v *= 100.0;
        for (double& v : hi) v *= 100.0;
      }
      ax.band(x, lo, hi, plot::palette(k), 0.2);
    }
    // rows without a finished episode of the task are skipped, not drawn as gaps
    std::vector<double> xf, yf;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (std::isfinite(y[i])) xf.push_back(x[i]), yf.push_back(y[i]);
    }
    ax.line(xf, yf, plot::Style{plot::palette(k), 2}, kTasks[k]);
    ++drawn;
  }
  const bool steps = xcol == "steps";
  ax.xlabel(steps ? "env steps" : "wall time (s)");
  ax.ylabel(metric == "success" ? "success rate (%)" : "mean episode return");
  if (metric == "success") ax.ylim(0, 100);
  std::string t = (metric == "success" ? "success rate" : "episode return") + std::string(" vs ") +
                  (steps ? "env steps" : "wall time");
  if (!title.empty()) t = title + ": " + t;
  if (window > 1) t += " (moving average of " + std::to_string(window) + " rows)";
  if (logs.size() > 1) t += ", mean of " + std::to_string(logs.size()) + " runs, 95% CI";
  ax.title(t);
  ax.legend(metric == "success" ? plot::Corner::bottom_right : plot::Corner::top_left);
  if (drawn == 0) ax.title(t + " (no finished episodes yet)");
  cv::Mat img = plot::figure(1100, 650);
  ax.draw(img, cv::Rect(0, 0, img.cols, img.rows));
  const std::string path = (fs::path(out_dir) / (metric + "_vs_" + (steps ? "steps" : "wall") + ".png")).string();
  plot::save_png(img, path);
  return path;
}

std::string diagnostics_figure(const std::vector<TrainingLog>& logs, const std::string& out_dir,
                               const std::string& title) {
  const char* const cols[] = {"policy_loss", "value_loss", "kl", "action_std", "lr", "sps"};
  const int window = window_for(logs);
  cv::Mat img = plot::figure(1500, 820);
  if (!title.empty()) plot::suptitle(img, title + ": optimisation diagnostics");
  for (int i = 0; i < 6; ++i) {
    plot::Axes ax;
    if (logs.front().column(cols[i]) >= 0) {
      const Series s = across(logs, "steps", cols[i], cols[i] == std::string("lr") ? 1 : window);
      if (logs.size() > 1) ax.band(s.x, s.lo, s.hi, plot::palette(i), 0.2);
      ax.line(s.x, s.mean, plot::Style{plot::palette(i), 2});
    }
    ax.title(cols[i]);
    ax.xlabel("env steps");
    ax.legend(plot::Corner::none);
    const int w = img.cols / 3, h = (img.rows - 40) / 2;
    ax.draw(img, cv::Rect((i % 3) * w, 40 + (i / 3) * h, w, h));
  }
  const std::string path = (fs::path(out_dir) / "diagnostics.png").string();
  plot::save_png(img, path);
  return path;
}

}  // namespace

int TrainingLog::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

std::vector<double> TrainingLog::values(const std::string& name) const {
  const int c = column(name);
  if (c < 0) throw std::runtime_error(path + ": no column \"" + name + "\"");
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r[static_cast<std::size_t>(c)]);
  return v;
}

TrainingLog read_training_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the training log");
  TrainingLog log;
  log.path = path;
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw std::runtime_error(path + ": empty, expected a CSV header");
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) log.columns.push_back(cell);
  }
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      if (cell == "nan" || cell.empty()) {
        row.push_back(NAN);
        continue;
      }
      std::size_t used = 0;
      double x = 0;
      try {
        x = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != cell.size()) {
        throw std::runtime_error(path + ":" + std::to_string(lineno) + ": \"" + cell + "\" is not a number");
      }
      if (!std::isfinite(x))  // "nan" marks a missing value; an infinity is no value a run writes
        throw std::runtime_error(path + ":" + std::to_string(lineno) + ": \"" + cell + "\" is not a finite number");
      row.push_back(x);
    }
    if (row.size() != log.columns.size()) {
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": " + std::to_string(row.size()) +
                               " cells, header has " + std::to_string(log.columns.size()));
    }
    log.rows.push_back(std::move(row));
  }
  return log;
}

std::vector<std::string> write_training_curves(const std::vector<std::string>& logs,
                                               const std::string& out_dir, const std::string& title) {
  if (logs.empty()) throw std::runtime_error("training curves: no log given");
  std::vector<TrainingLog> parsed;
  for (const auto& p : logs) {
    parsed.push_back(read_training_log(p));
    if (parsed.back().rows.empty()) throw std::runtime_error(p + ": no rows");
    // the x axes, checked before any file is written: there, finite, >= 0, never decreasing
    for (const char* x : {"steps", "wall_s"}) {
      const std::vector<double> v = parsed.back().values(x);
      for (std::size_t i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i]) || v[i] < 0 || (i > 0 && v[i] < v[i - 1]))
          throw std::runtime_error(p + ": data row " + std::to_string(i + 1) + ": " + x + " = " + std::to_string(v[i]) +
                                   (std::isfinite(v[i]) && v[i] >= 0 ? " is below the row before"
                                                                     : ", expected a finite number >= 0"));
    }
    // the per-task columns the figures draw: there, and success rates in [0, 1]
    for (const char* task : kTasks) {
      for (const char* m : {"_return", "_success"}) {
        const std::string col = std::string(task) + m;
        if (parsed.back().column(col) < 0)
          throw std::runtime_error(p + ": no column \"" + col + "\" (not a gear train log)");
      }
      const std::vector<double> sr = parsed.back().values(std::string(task) + "_success");
      for (std::size_t i = 0; i < sr.size(); ++i)
        if (std::isfinite(sr[i]) && (sr[i] < 0 || sr[i] > 1))
          throw std::runtime_error(p + ": data row " + std::to_string(i + 1) + ": " + task +
                                   "_success = " + std::to_string(sr[i]) + ", expected a rate in [0, 1]");
    }
  }
  fs::create_directories(out_dir);
  std::vector<std::string> out;
  for (const char* x : {"steps", "wall_s"}) {
    for (const char* m : {"return", "success"}) out.push_back(task_figure(parsed, m, x, out_dir, title));
  }
  out.push_back(diagnostics_figure(parsed, out_dir, title));
  return out;
}

}  // namespace gear::reports
