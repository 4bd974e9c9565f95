// Evaluation figures from EpisodeResults (trajectories, time series, SR vs command).
#include "reports/eval_plots.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "metrics/wilson.h"
#include "reports/plot.h"

namespace gear::reports {
namespace {

namespace fs = std::filesystem;
using harness::EpisodeResult;
using harness::Task;
constexpr double kRadToDeg = 57.29577951308232;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// "w = 5.20 rad/s" etc. (Hershey fonts have no Greek letters)
std::string cmd_text(const harness::Command& c) {
  switch (c.task) {
    case Task::hover: return "hover";
    case Task::flip: return "w=" + fmt("%.2f", c.scalar) + " rad/s";
    case Task::roll: return "N=" + fmt("%.2f", c.scalar);
    case Task::rotate: return "v=" + fmt("%.2f", c.scalar) + " m/s";
  }
  return "?";
}

std::string cmd_axis(Task t) {
  switch (t) {
    case Task::hover: return "command";
    case Task::flip: return "commanded loop rate w (rad/s)";
    case Task::roll: return "commanded turns N";
    case Task::rotate: return "commanded tangential speed v (m/s)";
  }
  return "command";
}

std::vector<const EpisodeResult*> recorded(const TaskRun& run, std::size_t max) {
  std::vector<const EpisodeResult*> out;
  for (const auto& e : run.episodes)
    if (e.trajectory.size() >= 2 && out.size() < max) out.push_back(&e);
  return out;
}

// ZYX Euler angles (roll, pitch, yaw) in degrees
Eigen::Vector3d euler_deg(const Eigen::Quaterniond& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  const double pitch = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
  const double yaw = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  return Eigen::Vector3d(roll, pitch, yaw) * kRadToDeg;
}

// break an angle series where it jumps (wraps and Euler flips; real rates turn < 12° per
// 10 ms step), so no vertical streaks are drawn
std::vector<double> break_wraps(const std::vector<double>& a) {
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (i > 0 && std::abs(a[i] - a[i - 1]) > 60) out.push_back(std::nan(""));
    out.push_back(a[i]);
  }
  return out;
}
std::vector<double> repeat_at_wraps(const std::vector<double>& t, const std::vector<double>& a) {
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (i > 0 && std::abs(a[i] - a[i - 1]) > 60) out.push_back(std::nan(""));
    out.push_back(t[i]);
  }
  return out;
}

void trajectory_figure(const PolicyRecord& p, const TaskRun& run, const ScenarioRecord& sc,
                       const std::string& path) {
  const auto eps = recorded(run, 5);
  if (eps.empty()) return;
  const int panel = 520;
  cv::Mat img = plot::figure(3 * panel, panel + 50);
  plot::suptitle(img, p.label + " - " + sc.name + ": trajectories (solid) and " +
                          (sc.task == Task::hover ? "targets (x)" : "references (dashed)"));
  const int axes_pair[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  const char* names[3] = {"x (m)", "y (m)", "z (m)"};
  const char* titles[3] = {"top view (x-y)", "side view (x-z)", "front view (y-z)"};
  for (int k = 0; k < 3; ++k) {
    plot::Axes ax;
    const int a = axes_pair[k][0], b = axes_pair[k][1];
    for (std::size_t i = 0; i < eps.size(); ++i) {
      const EpisodeResult& e = *eps[i];
      std::vector<double> x, y, rx, ry;
      for (const auto& s : e.trajectory) {
        x.push_back(s.p_w[a]);
        y.push_back(s.p_w[b]);
        rx.push_back(s.p_des_w[a]);
        ry.push_back(s.p_des_w[b]);
      }
      const plot::Color c = plot::palette(static_cast<int>(i));
      const std::string label = k == 0 ? "ep " + std::to_string(e.index) + " " +
                                             cmd_text(e.cmd) + " " +
                                             std::string(to_string(e.exit))
                                       : "";
      if (sc.task == Task::hover) {
        ax.points({rx.back()}, {ry.back()}, {c, 2, plot::LineStyle::solid, plot::Marker::cross, 7});
      } else {
        ax.line(rx, ry, {c, 1, plot::LineStyle::dashed});
      }
      ax.line(x, y, {c, 2}, label);
      ax.points({x.front()}, {y.front()}, {c, 1, plot::LineStyle::solid, plot::Marker::circle, 5});
    }
    if (k == 0) {
      // legend entries for the marks shared by all episodes
      const plot::Style start{plot::kBlack, 1, plot::LineStyle::solid, plot::Marker::circle, 5};
      ax.points({std::nan("")}, {std::nan("")}, start, "start");
      if (sc.task == Task::hover)
        ax.points({std::nan("")}, {std::nan("")},
                  {plot::kBlack, 2, plot::LineStyle::solid, plot::Marker::cross, 7}, "target");
      else
        ax.line({std::nan("")}, {std::nan("")}, {plot::kBlack, 1, plot::LineStyle::dashed},
                "reference");
    }
    ax.equal_aspect();
    ax.title(titles[k]);
    ax.xlabel(names[a]);
    ax.ylabel(names[b]);
    ax.draw(img, cv::Rect(k * panel, 40, panel, panel));
  }
  plot::save_png(img, path);
}

void timeseries_figure(const PolicyRecord& p, const TaskRun& run, const ScenarioRecord& sc,
                       const std::string& path) {
  const auto eps = recorded(run, 1);
  if (eps.empty()) return;
  const EpisodeResult& e = *eps[0];
  std::vector<double> t;
  std::vector<double> pos[3], pdes[3], att[3], rate[3], rdes[3], thrust[4], act[4], tilt;
  for (const auto& s : e.trajectory) {
    t.push_back(s.t_s);
    const Eigen::Vector3d eul = euler_deg(s.q_wb);
    // angle between body and world z: continuous through flips and rolls
    tilt.push_back(std::acos(std::clamp((s.q_wb * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)) *
                   kRadToDeg);
    for (int i = 0; i < 3; ++i) {
      pos[i].push_back(s.p_w[i]);
      pdes[i].push_back(s.p_des_w[i]);
      att[i].push_back(eul[i]);
      rate[i].push_back(s.omega_b[i]);
      rdes[i].push_back(s.omega_des_b[i]);
    }
    for (int i = 0; i < 4; ++i) {
      thrust[i].push_back(s.motor_thrust_n[i]);
      act[i].push_back(s.action[i]);
    }
  }
  const int w = 1100, h = 250, top = 44;
  cv::Mat img = plot::figure(w, top + 5 * h);
  plot::suptitle(img, p.label + " - " + sc.name + ": episode " + std::to_string(e.index) + ", " +
                          cmd_text(e.cmd) + ", " + std::string(to_string(e.exit)));
  const char* xyz[3] = {"x", "y", "z"};
  const char* rpy[3] = {"roll", "pitch", "yaw"};
  const char* act_names[4] = {"thrust", "w_x", "w_y", "w_z"};
  auto panel = [&](int row, plot::Axes& ax, const std::string& title, const std::string& ylabel) {
    ax.title(title);
    ax.ylabel(ylabel);
    ax.xlim(t.front(), t.back());
    if (row == 4) ax.xlabel("time (s)");
    ax.draw(img, cv::Rect(0, top + row * h, w, h));
  };
  {
    plot::Axes ax;
    for (int i = 0; i < 3; ++i) {
      ax.line(t, pdes[i], {plot::palette(i), 1, plot::LineStyle::dashed});
      ax.line(t, pos[i], {plot::palette(i), 2}, xyz[i]);
    }
    ax.line({std::nan("")}, {std::nan("")}, {plot::kBlack, 1, plot::LineStyle::dashed}, "reference");
    panel(0, ax, "position (world)", "m");
  }
  {
    plot::Axes ax;
    for (int i = 0; i < 3; ++i)
      ax.line(repeat_at_wraps(t, att[i]), break_wraps(att[i]), {plot::palette(i), 2}, rpy[i]);
    ax.line(t, tilt, {plot::kBlack, 1}, "tilt");
    panel(1, ax, "attitude: ZYX Euler angles (roll and yaw jump by 180 deg where |pitch| passes 90) and tilt",
          "deg");
  }
  {
    plot::Axes ax;
    for (int i = 0; i < 3; ++i) {
      ax.line(t, rdes[i], {plot::palette(i), 1, plot::LineStyle::dashed});
      ax.line(t, rate[i], {plot::palette(i), 2}, std::string("w_") + xyz[i]);
    }
    ax.line({std::nan("")}, {std::nan("")}, {plot::kBlack, 1, plot::LineStyle::dashed}, "desired");
    panel(2, ax, "body rates", "rad/s");
  }
  {
    plot::Axes ax;
    for (int i = 0; i < 4; ++i)
      ax.line(t, thrust[i], {plot::palette(i), 2}, "motor " + std::to_string(i + 1));
    panel(3, ax, "motor thrusts (lagged)", "N");
  }
  {
    plot::Axes ax;
    for (int i = 0; i < 4; ++i) ax.line(t, act[i], {plot::palette(i), 2}, act_names[i]);
    ax.ylim(-1.1, 1.1);
    panel(4, ax, "policy action (normalised)", "[-1, 1]");
  }
  plot::save_png(img, path);
}

struct Bin {
  double sum_x = 0;
  int n = 0, k = 0;
};

using EpisodeValue = double (*)(const EpisodeResult&);

// bins of a per-episode value: one per value when there are few distinct values (a set,
// integer turns, latencies in ms), else equal-width bins over [lo, hi] widened to the data
std::vector<Bin> bin_by(const TaskRun& run, EpisodeValue value, double lo, double hi) {
  std::set<double> distinct;
  for (const auto& e : run.episodes) distinct.insert(value(e));
  std::vector<Bin> bins;
  if (distinct.size() <= 21) {
    std::map<double, Bin> by_value;
    for (const auto& e : run.episodes) {
      Bin& b = by_value[value(e)];
      b.sum_x += value(e);
      ++b.n;
      b.k += e.success ? 1 : 0;
    }
    for (const auto& [v, b] : by_value) bins.push_back(b);
    return bins;
  }
  const int n_bins = 16;
  lo = std::min(lo, *distinct.begin());
  hi = std::max(hi, *distinct.rbegin());
  bins.resize(n_bins);
  for (const auto& e : run.episodes) {
    const int i = std::clamp(static_cast<int>((value(e) - lo) / (hi - lo) * n_bins), 0,
                             n_bins - 1);
    bins[i].sum_x += value(e);
    ++bins[i].n;
    bins[i].k += e.success ? 1 : 0;
  }
  std::erase_if(bins, [](const Bin& b) { return b.n == 0; });
  return bins;
}

double command_of(const EpisodeResult& e) { return e.cmd.scalar; }

// beyond rounding (a fixed wind speed in a drawn direction is 5 ± 1 ulp)
bool varies(const TaskRun& run, EpisodeValue value) {
  const double x0 = value(run.episodes.front());
  for (const auto& e : run.episodes)
    if (std::abs(value(e) - x0) > 1e-9 * std::max(1.0, std::abs(x0))) return true;
  return false;
}

// the conditions an SR-vs-factor figure can be drawn against (harness::EpisodeConditions);
// an airframe factor (min_ratio > 1) only where it spreads wider than the usual ±10 %
// randomisation (max/min ≥ min_ratio; ±10 % gives 1.22), the others wherever they vary
struct Factor {
  const char* slug;
  const char* axis;
  EpisodeValue value;
  double min_ratio = 1;
};
constexpr double kAirframeRatio = 1.3;
const Factor kFactors[] = {
    {"mass", "mass factor (x nominal)", [](const EpisodeResult& e) { return e.conditions.mass; },
     kAirframeRatio},
    {"inertia", "inertia factor (x nominal)", [](const EpisodeResult& e) { return e.conditions.inertia; },
     kAirframeRatio},
    {"motor_f_max", "motor thrust factor (x nominal)",
     [](const EpisodeResult& e) { return e.conditions.motor_f_max; }, kAirframeRatio},
    {"motor_tau", "motor time constant factor (x nominal)",
     [](const EpisodeResult& e) { return e.conditions.motor_tau; }, kAirframeRatio},
    {"drag", "drag factor (x nominal)", [](const EpisodeResult& e) { return e.conditions.drag; },
     kAirframeRatio},
    {"wind", "mean wind speed (m/s)", [](const EpisodeResult& e) { return e.conditions.wind_speed_m_s; }},
    {"action_delay", "action delay (ms)", [](const EpisodeResult& e) { return e.conditions.action_delay_ms; }},
    {"observation_delay", "observation delay (ms)",
     [](const EpisodeResult& e) { return e.conditions.observation_delay_ms; }},
    {"position_bias", "position sensor bias |b_p| (m)",
     [](const EpisodeResult& e) { return e.conditions.bias_p_m; }},
    {"velocity_bias", "velocity sensor bias |b_v| (m/s)",
     [](const EpisodeResult& e) { return e.conditions.bias_v_m_s; }},
    {"rate_bias", "body-rate sensor bias |b_w| (rad/s)",
     [](const EpisodeResult& e) { return e.conditions.bias_omega_rad_s; }},
};

// success rate (Wilson 95 % bars) against value, one curve per policy; returns the number
// of curves drawn (0: nothing to plot)
int sr_curves(plot::Axes& ax, const EvalReport& r, int scenario, EpisodeValue value, double lo,
              double hi, double min_ratio = 1) {
  int curves = 0;
  for (std::size_t pi = 0; pi < r.policies.size(); ++pi)
    for (const auto& run : r.policies[pi].runs) {
      if (run.scenario != scenario || run.episodes.empty() || !varies(run, value)) continue;
      if (min_ratio > 1) {
        double mn = 1e300, mx = -1e300;
        for (const auto& e : run.episodes) mn = std::min(mn, value(e)), mx = std::max(mx, value(e));
        if (!(mx >= min_ratio * mn)) continue;
      }
      std::vector<double> x, y, ci_lo, ci_hi;
      for (const Bin& b : bin_by(run, value, lo, hi)) {
        const auto ci = metrics::wilson_interval(b.k, b.n);
        x.push_back(b.sum_x / b.n);
        y.push_back(100.0 * b.k / b.n);
        ci_lo.push_back(100 * ci.lo);
        ci_hi.push_back(100 * ci.hi);
      }
      const plot::Style style = plot::curve_style(static_cast<int>(pi));
      ax.line(x, y, style);
      ax.errorbar(x, y, ci_lo, ci_hi, style, r.policies[pi].label);
      ++curves;
    }
  return curves;
}

// more curves than fit a corner of the axes (a campaign's 20-odd policies): the legend goes
// beside the axes and the figure grows to hold it
constexpr int kLegendInsideMax = 8;
void draw_sr_figure(const plot::Axes& axes, int curves, const std::string& path) {
  plot::Axes ax = axes;
  int width = 900, height = 520;
  if (curves > kLegendInsideMax) {
    ax.legend(plot::Corner::outside_right);
    width = 1200;
    height = std::max(height, plot::legend_height(curves + 1) + 100);  // + the span's entry
  }
  cv::Mat img = plot::figure(width, height);
  ax.draw(img, cv::Rect(0, 0, width, height));
  plot::save_png(img, path);
}

// one figure per condition that varies within the scenario (mass, wind, delay, ...)
void sr_vs_factor_figure(const EvalReport& r, int scenario, const Factor& f, const std::string& path) {
  const ScenarioRecord& sc = r.scenarios[scenario];
  plot::Axes ax;
  const int curves = sr_curves(ax, r, scenario, f.value, 1e300, -1e300, f.min_ratio);
  if (curves == 0) return;
  ax.ylim(-3, 103);
  ax.title(sc.name + ": success rate vs " + f.slug + " (95 % Wilson intervals)");
  ax.xlabel(f.axis);
  ax.ylabel("success rate (%)");
  draw_sr_figure(ax, curves, path);
}

void sr_vs_cmd_figure(const EvalReport& r, int scenario, const std::string& path) {
  const ScenarioRecord& sc = r.scenarios[scenario];
  plot::Axes ax;
  ax.span_x(sc.train.lo, sc.train.hi, {120, 200, 120}, 0.3, "training range (ID)");
  const int curves = sr_curves(ax, r, scenario, command_of, sc.cmd.lo, sc.cmd.hi);
  if (curves == 0) return;
  ax.ylim(-3, 103);
  ax.title(sc.name + ": success rate vs command (95 % Wilson intervals)");
  ax.xlabel(cmd_axis(sc.task));
  ax.ylabel("success rate (%)");
  draw_sr_figure(ax, curves, path);
}

}  // namespace

std::string file_slug(const std::string& s) {
  std::string out;
  for (char c : s) {
    const char l = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    out += (std::isalnum(static_cast<unsigned char>(l)) || l == '_' || l == '-') ? l : '-';
  }
  return out.empty() ? "unnamed" : out;
}

std::vector<std::string> write_eval_plots(const EvalReport& r, const std::string& dir) {
  // scenario names in file names; a repeated name gets its index so files stay distinct
  std::vector<std::string> sc_slug;
  for (std::size_t s = 0; s < r.scenarios.size(); ++s) {
    std::string slug = file_slug(r.scenarios[s].name);
    for (std::size_t o = 0; o < s; ++o)
      if (r.scenarios[o].name == r.scenarios[s].name) slug.append(1, '-').append(std::to_string(s));  // (no "lit" + string&&: GCC 12 -Wrestrict)
    sc_slug.push_back(slug);
  }
  std::vector<std::string> written;
  auto emit = [&](const std::string& name, auto&& draw) {
    const std::string path = (fs::path(dir) / name).string();
    draw(path);
    if (fs::exists(path)) written.push_back(name);
  };
  for (const auto& p : r.policies)
    for (const auto& run : p.runs) {
      const ScenarioRecord& sc = r.scenarios.at(run.scenario);
      const std::string stem = file_slug(p.label) + "_" + sc_slug.at(run.scenario) + ".png";
      emit("trajectories_" + stem, [&](const std::string& f) { trajectory_figure(p, run, sc, f); });
      emit("timeseries_" + stem, [&](const std::string& f) { timeseries_figure(p, run, sc, f); });
    }
  for (std::size_t s = 0; s < r.scenarios.size(); ++s) {
    emit("sr_vs_cmd_" + sc_slug[s] + ".png",
         [&](const std::string& f) { sr_vs_cmd_figure(r, static_cast<int>(s), f); });
    for (const Factor& factor : kFactors)
      emit("sr_vs_" + std::string(factor.slug) + "_" + sc_slug[s] + ".png", [&](const std::string& f) {
        sr_vs_factor_figure(r, static_cast<int>(s), factor, f);
      });
  }
  return written;
}

}  // namespace gear::reports
