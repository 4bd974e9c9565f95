// Sequence flight figures on the OpenCV plotting layer (see fly_plots.h).
#include "reports/fly_plots.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "reports/plot.h"
#include "reports/render_scene.h"

namespace gear::reports {
namespace {

using harness::FlightSample;
using harness::SequenceEpisode;

plot::Color step_color(int k) {
  const std::uint8_t* c = kStepRgb[k % kStepColours];
  return plot::Color(c[2], c[1], c[0]);  // BGR
}

// one projection: component indices a (horizontal axis) and b (vertical axis)
plot::Axes projection(const harness::Sequence& seq, const std::vector<const SequenceEpisode*>& eps,
                      int a, int b) {
  static const char* names[3] = {"x (m)", "y (m)", "z (m)"};
  plot::Axes ax;
  ax.equal_aspect();
  ax.xlabel(names[a]);
  ax.ylabel(names[b]);
  ax.title(std::string(names[a]).substr(0, 1) + "-" + std::string(names[b]).substr(0, 1));
  // other repetitions first, thin grey, underneath
  for (std::size_t e = 1; e < eps.size(); ++e) {
    std::vector<double> x, y;
    for (const FlightSample& s : eps[e]->log) {
      x.push_back(s.p_w[a]);
      y.push_back(s.p_w[b]);
    }
    ax.line(x, y, {plot::Color(190, 190, 190), 1}, e == 1 ? "other repetitions" : "");
  }
  // the first repetition, one colour per step (segments overlap by one sample)
  const auto& log = eps.front()->log;
  std::set<int> labelled;
  std::size_t i = 0;
  while (i < log.size()) {
    const int k = log[i].step;
    std::vector<double> x, y;
    if (i > 0) {
      x.push_back(log[i - 1].p_w[a]);
      y.push_back(log[i - 1].p_w[b]);
    }
    for (; i < log.size() && log[i].step == k; ++i) {
      x.push_back(log[i].p_w[a]);
      y.push_back(log[i].p_w[b]);
    }
    // a step flown twice (after a resumed command) gets one legend entry
    const bool first_of_step = labelled.insert(k).second;
    ax.line(x, y, {step_color(k), 2},
            first_of_step ? std::to_string(k) + " " + seq.steps[k].name : "");
  }
  // where commands were issued (step 0 at t = 0 included)
  std::vector<double> mx, my;
  for (const auto& ev : eps.front()->events) {
    if (ev.step == 0) continue;
    mx.push_back(ev.p_w[a]);
    my.push_back(ev.p_w[b]);
  }
  ax.points(mx, my, {plot::Color(30, 30, 220), 2, plot::LineStyle::solid, plot::Marker::cross, 6},
            "trigger fired");
  // fixed targets and centres of the sequence
  std::vector<double> tx, ty;
  for (const auto& st : seq.steps) {
    if (st.anchor_from_state) continue;
    tx.push_back(st.geometry.anchor_w[a]);
    ty.push_back(st.geometry.anchor_w[b]);
  }
  ax.points(tx, ty, {plot::kBlack, 2, plot::LineStyle::solid, plot::Marker::square, 5},
            "target / centre");
  return ax;
}

// a time series panel: shaded steps, a line per component
template <class Get>
plot::Axes series(const harness::Sequence& seq, const SequenceEpisode& ep, const char* title,
                  const char* ylabel, const std::vector<std::string>& labels, Get get,
                  bool step_legend) {
  plot::Axes ax;
  ax.title(title);
  ax.ylabel(ylabel);
  ax.xlabel("t (s)");
  const auto& log = ep.log;
  const double t_end = log.back().t_s;
  for (std::size_t e = 0; e < ep.events.size(); ++e) {
    const double t0 = ep.events[e].t_s;
    const double t1 = e + 1 < ep.events.size() ? ep.events[e + 1].t_s : t_end;
    const int k = ep.events[e].step;
    ax.span_x(t0, t1, step_color(k), 0.15,
              step_legend ? std::to_string(k) + " " + seq.steps[k].name : "");
  }
  for (std::size_t c = 0; c < labels.size(); ++c) {
    std::vector<double> t, y;
    for (const FlightSample& s : log) {
      t.push_back(s.t_s);
      y.push_back(get(s, int(c)));
    }
    ax.line(t, y, {plot::palette(int(c)), 2}, labels[c]);
  }
  ax.legend(plot::Corner::best);
  return ax;
}

}  // namespace

void write_fly_plots(const harness::Sequence& seq, const std::vector<SequenceEpisode>& episodes,
                     const std::string& dir) {
  std::vector<const SequenceEpisode*> eps;
  for (const auto& e : episodes)
    if (e.log.size() >= 2) eps.push_back(&e);
  if (eps.empty()) throw std::runtime_error("fly plots: no repetition has a flight log");
  std::filesystem::create_directories(dir);

  {
    cv::Mat img = plot::figure(1800, 640);
    const int w = 600;
    projection(seq, eps, 0, 1).draw(img, cv::Rect(0, 40, w, 600));
    projection(seq, eps, 0, 2).draw(img, cv::Rect(w, 40, w, 600));
    projection(seq, eps, 1, 2).draw(img, cv::Rect(2 * w, 40, w, 600));
    const auto& e0 = *eps.front();
    plot::suptitle(img, seq.name + ": repetition " + std::to_string(e0.index) + " (" +
                            (e0.success ? "success" : "failed: " + e0.reason) + "), " +
                            std::to_string(eps.size() - 1) + " more in grey");
    plot::save_png(img, (std::filesystem::path(dir) / "fly_projections.png").string());
  }
  {
    const SequenceEpisode& ep = *eps.front();
    cv::Mat img = plot::figure(1400, 1240);
    const int h = 300;
    series(
        seq, ep, "position", "m", {"x", "y", "z"},
        [](const FlightSample& s, int c) { return s.p_w[c]; }, true)
        .draw(img, cv::Rect(0, 40, 1400, h));
    series(
        seq, ep, "velocity", "m/s", {"vx", "vy", "vz"},
        [](const FlightSample& s, int c) { return s.v_w[c]; }, false)
        .draw(img, cv::Rect(0, 40 + h, 1400, h));
    series(
        seq, ep, "body rates", "rad/s", {"wx", "wy", "wz"},
        [](const FlightSample& s, int c) { return s.omega_b[c]; }, false)
        .draw(img, cv::Rect(0, 40 + 2 * h, 1400, h));
    series(
        seq, ep, "motor thrusts", "N", {"f1", "f2", "f3", "f4"},
        [](const FlightSample& s, int c) { return s.motor_thrust_n[c]; }, false)
        .draw(img, cv::Rect(0, 40 + 3 * h, 1400, h));
    plot::suptitle(img, seq.name + ": repetition " + std::to_string(ep.index) +
                            " time series (shading: active step)");
    plot::save_png(img, (std::filesystem::path(dir) / "fly_timeseries.png").string());
  }
}

}  // namespace gear::reports
