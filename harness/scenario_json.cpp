// Strict JSON loader of scenario files (layout in harness/scenario.h): every message names
// the file, the key (dotted path), the offending value and what was expected.
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "harness/json_limits.h"
#include "harness/scenario.h"
#include "harness/sha256.h"

namespace gear::harness {

namespace {

using nlohmann::json;
constexpr double kPi = 3.141592653589793;

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

class Reader {
 public:
  explicit Reader(const std::string& file) : file_(file) {}

  [[noreturn]] void fail(const std::string& key, const json* value,
                         const std::string& expected) const {
    std::string msg = file_ + ": key '" + key + "'";
    if (value) msg += " = " + json_excerpt(*value);
    msg += ": " + expected;
    throw ScenarioError(msg);
  }

  // j must be an object with exactly the required keys (plus any optional ones)
  void keys(const json& j, const std::string& where, const std::vector<std::string>& required,
            const std::vector<std::string>& optional = {}) const {
    if (!j.is_object()) fail(where.empty() ? "(top level)" : where, &j, "expected an object");
    std::set<std::string> allowed(required.begin(), required.end());
    allowed.insert(optional.begin(), optional.end());
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!allowed.count(it.key())) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        throw ScenarioError(file_ + ": unknown key '" + join(where, it.key()) +
                            "' (allowed here: " + list + ")");
      }
    }
    for (const auto& r : required)
      if (!j.contains(r)) throw ScenarioError(file_ + ": missing key '" + join(where, r) + "'");
  }

  static std::string join(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }

  // a number in [lo, hi] (open ends where asked)
  double number(const json& j, const std::string& where, const std::string& key, double lo,
                double hi, bool lo_open = false, bool hi_open = false) const {
    const json& v = j.at(key);
    const std::string range = std::string(lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) +
                              (hi_open ? ")" : "]");
    if (!v.is_number()) fail(join(where, key), &v, "expected a number in " + range);
    const double x = v.get<double>();
    if (!std::isfinite(x) || (lo_open ? x <= lo : x < lo) || (hi_open ? x >= hi : x > hi))
      fail(join(where, key), &v, "expected a number in " + range);
    return x;
  }

  long long integer(const json& j, const std::string& where, const std::string& key,
                    long long lo, long long hi) const {
    const json& v = j.at(key);
    // appended piecewise: "[" + std::string trips GCC 12's false -Wrestrict here
    std::string range(1, '[');
    range.append(std::to_string(lo)).append(", ").append(std::to_string(hi)).append(1, ']');
    if (!v.is_number_integer()) fail(join(where, key), &v, "expected an integer in " + range);
    const long long x = v.is_number_unsigned() && v.get<unsigned long long>() >
                                                      static_cast<unsigned long long>(hi)
                            ? hi + 1
                            : v.get<long long>();
    if (x < lo || x > hi) fail(join(where, key), &v, "expected an integer in " + range);
    return x;
  }

  std::string string(const json& j, const std::string& where, const std::string& key) const {
    const json& v = j.at(key);
    if (!v.is_string() || v.get<std::string>().empty())
      fail(join(where, key), &v, "expected a non-empty string");
    return v.get<std::string>();
  }

  // a number x (→ [x, x]) or [lo, hi], both in [min, max]
  CommandRange range_or_number(const json& j, const std::string& where, const std::string& key,
                               double min, double max) const {
    if (j.at(key).is_number()) {
      const double x = number(j, where, key, min, max);
      return {x, x};
    }
    const json& v = j.at(key);
    if (!v.is_array())
      fail(join(where, key), &v, "expected a number or [lo, hi] in [" + fmt(min) + ", " + fmt(max) + "]");
    return range(j, where, key, min, max);
  }

  bool boolean(const json& j, const std::string& where, const std::string& key) const {
    const json& v = j.at(key);
    if (!v.is_boolean()) fail(join(where, key), &v, "expected true or false");
    return v.get<bool>();
  }

  // [lo, hi] with lo <= hi, both in [min, max]
  CommandRange range(const json& j, const std::string& where, const std::string& key,
                     double min, double max) const {
    const json& v = j.at(key);
    const std::string what = "expected [lo, hi] with " + fmt(min) + " <= lo <= hi <= " + fmt(max);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      fail(join(where, key), &v, what);
    const double lo = v[0].get<double>(), hi = v[1].get<double>();
    if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi || lo < min || hi > max)
      fail(join(where, key), &v, what);
    return {lo, hi};
  }

 private:
  const std::string& file_;
};

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& path) {
  const Reader rd(path);
  json j = parse_json_checked<ScenarioError>(text, path);
  rd.keys(j, "",
          {"name", "task", "episodes", "seed", "command", "train_range", "task_params", "start",
           "physics", "observation_noise"},
          {"description", "wind", "latency", "sensor_bias"});

  Scenario sc;
  sc.path = path;
  sc.sha256 = sha256_hex(text);
  sc.name = rd.string(j, "", "name");
  // the name becomes a report's row, a Markdown cell and part of plot file names
  if (sc.name.size() > 100 || sc.name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                                          "0123456789._+-") != std::string::npos)
    rd.fail("name", &j["name"], "expected at most 100 of the characters A-Z a-z 0-9 . _ + -");
  if (j.contains("description") && !j["description"].is_string())
    rd.fail("description", &j["description"], "expected a string");
  {
    const std::string t = rd.string(j, "", "task");
    try {
      sc.task = task_from_string(t);
    } catch (const std::invalid_argument&) {
      rd.fail("task", &j["task"], "expected one of hover, flip, roll, rotate");
    }
  }
  sc.episodes = static_cast<int>(rd.integer(j, "", "episodes", 1, 10'000'000));
  {
    const json& v = j["seed"];
    if (!v.is_number_integer() || (v.is_number_integer() && !v.is_number_unsigned() &&
                                   v.get<long long>() < 0))
      rd.fail("seed", &v, "expected an integer in [0, 2^64 - 1]");
    sc.seed = v.get<std::uint64_t>();
  }

  // command distribution
  const ScalarLimits lim = scalar_limits(sc.task);
  const std::string tname(to_string(sc.task));
  {
    const json& c = j["command"];
    if (!c.is_object()) rd.fail("command", &c, "expected an object");
    if (!c.contains("distribution")) throw ScenarioError(path + ": missing key 'command.distribution'");
    const std::string dist = rd.string(c, "command", "distribution");
    if (dist == "uniform") {
      rd.keys(c, "command", {"distribution", "range"});
      if (sc.task == Task::roll)
        rd.fail("command.distribution", &c["distribution"],
                "roll turns are integers: expected \"set\" with integer values");
      sc.distribution = CommandDistribution::uniform;
      sc.cmd = rd.range(c, "command", "range", lim.lo, lim.hi);
    } else if (dist == "set") {
      rd.keys(c, "command", {"distribution", "values"});
      sc.distribution = CommandDistribution::set;
      const json& v = c["values"];
      const std::string what = "expected a non-empty array of " +
                               std::string(sc.task == Task::roll ? "integers" : "numbers") +
                               " in [" + fmt(lim.lo) + ", " + fmt(lim.hi) + "] for " + tname;
      if (!v.is_array() || v.empty()) rd.fail("command.values", &v, what);
      for (const json& x : v) {
        if (!x.is_number()) rd.fail("command.values", &v, what);
        const double d = x.get<double>();
        if (!std::isfinite(d) || d < lim.lo || d > lim.hi ||
            (sc.task == Task::roll && d != std::round(d)))
          rd.fail("command.values", &v, what);
        sc.cmd_values.push_back(d);
      }
      double lo = sc.cmd_values[0], hi = sc.cmd_values[0];
      for (double d : sc.cmd_values) lo = std::min(lo, d), hi = std::max(hi, d);
      sc.cmd = {lo, hi};
    } else {
      rd.fail("command.distribution", &c["distribution"], "expected \"uniform\" or \"set\"");
    }
  }
  sc.train = rd.range(j, "", "train_range", lim.lo, lim.hi);

  // task constants
  {
    const json& t = j["task_params"];
    const std::string w = "task_params";
    rd.keys(t, w,
            {"horizon_s", "hover_pos_tol_m", "hover_att_tol_rad", "hover_settle_speed_m_s",
             "hover_settle_rate_rad_s", "rotate_radius_m", "rotate_radius_tol_m",
             "flip_radius_m", "flip_angle_rad", "flip_loops", "roll_rate_rad_s",
             "roll_brake_1_s", "roll_tol_rad"});
    TaskParams& p = sc.task_params;
    // at least ten policy steps: a horizon under one step ran as one step, and a rotate
    // "circle" of 10 ms succeeded
    p.horizon_s = rd.number(t, w, "horizon_s", 0.1, 60);
    p.hover_pos_tol_m = rd.number(t, w, "hover_pos_tol_m", 0, 10, true);
    p.hover_att_tol_rad = rd.number(t, w, "hover_att_tol_rad", 0, kPi, true);
    p.hover_settle_speed_m_s = rd.number(t, w, "hover_settle_speed_m_s", 0, 10, true);
    p.hover_settle_rate_rad_s = rd.number(t, w, "hover_settle_rate_rad_s", 0, 50, true);
    p.rotate_radius_m = rd.number(t, w, "rotate_radius_m", 0.1, 10);
    p.rotate_radius_tol_m = rd.number(t, w, "rotate_radius_tol_m", 0, 10, true);
    p.flip_radius_m = rd.number(t, w, "flip_radius_m", 0.05, 5);
    p.flip_angle_rad = rd.number(t, w, "flip_angle_rad", 0, 20 * kPi, true);
    p.flip_loops = static_cast<int>(rd.integer(t, w, "flip_loops", 1, 10));
    p.roll_rate_rad_s = rd.number(t, w, "roll_rate_rad_s", 0, 60, true);
    p.roll_brake_1_s = rd.number(t, w, "roll_brake_1_s", 0, 100, true);
    p.roll_tol_rad = rd.number(t, w, "roll_tol_rad", 0, kPi, true);
  }
  // start ranges
  {
    const json& s = j["start"];
    const std::string w = "start";
    rd.keys(s, w,
            {"hover_offset_m", "hover_yaw_rad", "tilt_rad", "speed_m_s", "rate_rad_s",
             "motor_frac", "anchor_xy_m", "altitude_m", "altitude_jitter_m"});
    StartRanges& r = sc.start;
    r.hover_offset_m = rd.number(s, w, "hover_offset_m", 0, 10);
    r.hover_yaw_rad = rd.number(s, w, "hover_yaw_rad", 0, kPi);
    r.tilt_rad = rd.number(s, w, "tilt_rad", 0, kPi / 2);
    r.speed_m_s = rd.number(s, w, "speed_m_s", 0, 10);
    r.rate_rad_s = rd.number(s, w, "rate_rad_s", 0, 20);
    r.motor_frac = rd.number(s, w, "motor_frac", 0, 1);
    r.anchor_xy_m = rd.number(s, w, "anchor_xy_m", 0, 100);
    r.altitude_m = rd.number(s, w, "altitude_m", kMinStartAltitudeM, 100);
    r.altitude_jitter_m = rd.number(s, w, "altitude_jitter_m", 0, 10);
  }
  // physics
  {
    const json& p = j["physics"];
    rd.keys(p, "physics", {"preset", "randomization_level", "randomization"}, {"scale"});
    sc.preset = rd.string(p, "physics", "preset");
    try {
      (void)physics::preset(sc.preset);
    } catch (const std::invalid_argument& e) {
      rd.fail("physics.preset", &p["preset"], e.what());
    }
    sc.randomization_level =
        rd.number(p, "physics", "randomization_level", 0, physics::kMaxRandomizationLevel);
    const json& d = p["randomization"];
    const std::string w = "physics.randomization";
    rd.keys(d, w, {"mass", "inertia", "motor_f_max", "motor_tau", "drag"});
    const double spread = physics::kMaxRandomizationSpread;
    auto width = [&](const char* key) {
      const double x = rd.number(d, w, key, 0, spread);
      if (x * sc.randomization_level > spread)
        rd.fail(w + "." + key, &d[key],
                "randomization_level x width = " + fmt(x * sc.randomization_level) + " above " +
                    fmt(spread) + ": a factor 1 + level U[-w, w] could reach zero");
      return x;
    };
    sc.dr.mass = width("mass");
    sc.dr.inertia = width("inertia");
    sc.dr.motor_f_max = width("motor_f_max");
    sc.dr.motor_tau = width("motor_tau");
    sc.dr.drag = width("drag");
    if (p.contains("scale")) {
      const json& f = p["scale"];
      const std::string ws = "physics.scale";
      rd.keys(f, ws, {}, {"mass", "inertia", "motor_f_max", "motor_tau", "drag"});
      auto factor = [&](const char* key, double lo, double hi) {
        return f.contains(key) ? rd.number(f, ws, key, lo, hi, lo == 0) : 1.0;
      };
      // floors at a tenth: an inertia of 1e-100 is accepted by (0, 5] and gives NaN states
      sc.scale.mass = factor("mass", 0.1, 5);
      sc.scale.inertia = factor("inertia", 0.1, 5);
      sc.scale.motor_f_max = factor("motor_f_max", 0.1, 5);
      sc.scale.motor_tau = factor("motor_tau", 0.1, 10);
      sc.scale.drag = factor("drag", 0, 10);
    }
    // the shifted drone, and the weakest one randomisation can draw, must still fly
    const physics::QuadParams shifted = physics::scaled(physics::preset(sc.preset), sc.scale);
    const double twr = physics::thrust_to_weight(shifted);
    const double lvl = sc.randomization_level;
    const double worst = twr * (1 - lvl * sc.dr.motor_f_max) / (1 + lvl * sc.dr.mass);
    constexpr double kMinTwr = 1.2;
    if (twr < kMinTwr)
      rd.fail(p.contains("scale") ? "physics.scale" : "physics.preset",
              p.contains("scale") ? &p["scale"] : &p["preset"],
              "thrust-to-weight " + fmt(std::round(twr * 1000) / 1000) + " below " + fmt(kMinTwr) +
                  ": the drone could barely hover");
    if (worst < kMinTwr)
      rd.fail("physics.randomization_level", &p["randomization_level"],
              "the weakest drone drawn (mass +" + fmt(lvl * sc.dr.mass * 100) + " %, f_max -" +
                  fmt(lvl * sc.dr.motor_f_max * 100) + " %) has thrust-to-weight " + fmt(std::round(worst * 1000) / 1000) +
                  ", below " + fmt(kMinTwr));
  }
  // observation noise
  {
    const json& n = j["observation_noise"];
    const std::string w = "observation_noise";
    rd.keys(n, w, {"enabled", "p_m", "v_m_s", "omega_rad_s", "R"});
    sc.observation_noise = rd.boolean(n, w, "enabled");
    sc.noise.p_m = rd.number(n, w, "p_m", 0, 1);
    sc.noise.v_m_s = rd.number(n, w, "v_m_s", 0, 1);
    sc.noise.omega_rad_s = rd.number(n, w, "omega_rad_s", 0, 1);
    sc.noise.R = rd.number(n, w, "R", 0, 1);
  }
  // wind (physics/disturbance.h)
  if (j.contains("wind")) {
    const json& n = j["wind"];
    const std::string w = "wind";
    rd.keys(n, w, {}, {"speed_m_s", "direction_rad", "vertical_m_s", "gusts"});
    Scenario::Wind& wd = sc.wind;
    wd.enabled = true;
    if (n.contains("speed_m_s")) wd.speed_m_s = rd.range_or_number(n, w, "speed_m_s", 0, 30);
    if (n.contains("direction_rad"))
      wd.direction_rad = rd.range_or_number(n, w, "direction_rad", -2 * kPi, 2 * kPi);
    if (n.contains("vertical_m_s")) wd.vertical_m_s = rd.range_or_number(n, w, "vertical_m_s", -10, 10);
    if (n.contains("gusts")) {
      const json& g = n["gusts"];
      const std::string wg = "wind.gusts";
      if (!g.is_object() || !g.contains("model")) rd.fail(wg, &g, "expected an object with a \"model\"");
      const std::string model = rd.string(g, wg, "model");
      if (model == "none") {
        rd.keys(g, wg, {"model"});
      } else if (model == "ou") {
        rd.keys(g, wg, {"model", "intensity_m_s", "time_scale_s"});
        wd.gusts = physics::GustModel::ou;
        wd.intensity_m_s = rd.number(g, wg, "intensity_m_s", 0, 10);
        wd.time_scale_s = rd.number(g, wg, "time_scale_s", 0.01, 100);
      } else if (model == "dryden") {
        rd.keys(g, wg, {"model", "intensity_m_s", "length_scale_m"});
        wd.gusts = physics::GustModel::dryden;
        wd.intensity_m_s = rd.number(g, wg, "intensity_m_s", 0, 10);
        wd.length_scale_m = rd.number(g, wg, "length_scale_m", 0.1, 1000);
      } else {
        rd.fail(wg + ".model", &g["model"], "expected \"none\", \"ou\" or \"dryden\"");
      }
    }
  }
  // latency: on the physics step's grid, at most kMaxDelaySubsteps steps
  if (j.contains("latency")) {
    const json& n = j["latency"];
    const std::string w = "latency";
    rd.keys(n, w, {}, {"action_ms", "observation_ms"});
    const physics::QuadParams nominal = physics::preset(sc.preset);
    const double step_ms = 1000.0 * nominal.control.substep_s();
    auto ms = [&](const char* key) {
      const CommandRange r = rd.range_or_number(n, w, key, 0, physics::kMaxDelaySubsteps * step_ms);
      for (double x : {r.lo, r.hi})
        if (std::abs(x / step_ms - std::round(x / step_ms)) > 1e-9)
          rd.fail(w + "." + key, &n[key],
                  "expected a multiple of the physics step (" + fmt(step_ms) + " ms)");
      return r;
    };
    if (n.contains("action_ms")) sc.latency.action_ms = ms("action_ms");
    if (n.contains("observation_ms")) sc.latency.observation_ms = ms("observation_ms");
  }
  if (j.contains("sensor_bias")) {
    const json& n = j["sensor_bias"];
    const std::string w = "sensor_bias";
    rd.keys(n, w, {}, {"p_m", "v_m_s", "omega_rad_s"});
    if (n.contains("p_m")) sc.sensor_bias.p_m = rd.number(n, w, "p_m", 0, 2);
    if (n.contains("v_m_s")) sc.sensor_bias.v_m_s = rd.number(n, w, "v_m_s", 0, 2);
    if (n.contains("omega_rad_s")) sc.sensor_bias.omega_rad_s = rd.number(n, w, "omega_rad_s", 0, 2);
  }
  return sc;
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open the scenario file");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": read error");
  return parse_scenario(os.str(), path);
}

}  // namespace gear::harness
