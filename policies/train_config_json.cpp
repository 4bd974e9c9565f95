// JSON for TrainConfig (policies/train_config.h): a strict reader that names the file and
// the key path of every fault, and a writer of the fully resolved config.
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "harness/json_limits.h"
#include "physics/quad_params.h"
#include "physics/randomization.h"
#include "policies/agent.h"
#include "policies/train_config.h"

namespace gear::policies {

namespace {

using nlohmann::json;

// one JSON object being read: remembers the keys it consumed, rejects the rest
class Obj {
 public:
  Obj(const json& j, std::string path, const std::string& file) : j_(j), path_(std::move(path)), file_(file) {
    if (!j_.is_object()) fail(path_.empty() ? "<root>" : path_, "must be an object");
  }
  ~Obj() = default;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw TrainConfigError(file_ + ": " + key + ": " + what);
  }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  const json* find(const std::string& key) {
    seen_.insert(key);
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }

  void number(const std::string& key, double& out, double lo, double hi) {
    if (const json* v = find(key)) out = as_number(*v, key_path(key), lo, hi);
  }
  void integer(const std::string& key, int& out, long long lo, long long hi) {
    long long x = out;
    integer64(key, x, lo, hi);
    out = static_cast<int>(x);
  }
  void integer64(const std::string& key, long long& out, long long lo, long long hi) {
    if (const json* v = find(key)) {
      if (!v->is_number_integer()) fail(key_path(key), "must be an integer, got " + harness::json_excerpt(*v));
      const long long x = v->get<long long>();
      if (x < lo || x > hi) {
        fail(key_path(key), "value " + std::to_string(x) + " outside [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
      }
      out = x;
    }
  }
  void boolean(const std::string& key, bool& out) {
    if (const json* v = find(key)) {
      if (!v->is_boolean()) fail(key_path(key), "must be true or false, got " + harness::json_excerpt(*v));
      out = v->get<bool>();
    }
  }
  void string(const std::string& key, std::string& out) {
    if (const json* v = find(key)) {
      if (!v->is_string()) fail(key_path(key), "must be a string, got " + harness::json_excerpt(*v));
      out = v->get<std::string>();
    }
  }
  // a nested object, if present
  template <class F>
  void object(const std::string& key, F&& read) {
    if (const json* v = find(key)) {
      Obj sub(*v, key_path(key), file_);
      read(sub);
      sub.finish();
    }
  }
  // rejects every key not consumed
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!seen_.count(it.key())) {
        std::string allowed;
        for (const auto& k : seen_) allowed += (allowed.empty() ? "" : ", ") + k;
        fail(key_path(it.key()), "unknown key (allowed here: " + allowed + ")");
      }
    }
  }

  double as_number(const json& v, const std::string& where, double lo, double hi) const {
    if (!v.is_number()) fail(where, "must be a number, got " + harness::json_excerpt(v));
    const double x = v.get<double>();
    if (!(x >= lo && x <= hi)) {
      std::ostringstream os;
      os << "value " << x << " outside [" << lo << ", " << hi << "]";
      fail(where, os.str());
    }
    return x;
  }
  const std::string& file() const { return file_; }

 private:
  const json& j_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> seen_;
};

constexpr double kBig = 1e12;

// per-task values: one number for all, or an object with any of the task names
void per_task(Obj& o, const std::string& key, std::array<double, harness::kTaskCount>& out, double lo,
              double hi) {
  const json* v = o.find(key);
  if (!v) return;
  if (v->is_number()) {
    const double x = o.as_number(*v, o.key_path(key), lo, hi);
    out.fill(x);
    return;
  }
  Obj sub(*v, o.key_path(key), o.file());
  for (harness::Task t : harness::kAllTasks) {
    sub.number(std::string(harness::to_string(t)), out[static_cast<int>(t)], lo, hi);
  }
  sub.finish();
}

void read_commands(Obj& o, std::array<harness::CommandRange, harness::kTaskCount>& cmd) {
  for (harness::Task t : harness::kAllTasks) {
    const std::string name(harness::to_string(t));
    const json* v = o.find(name);
    if (!v) continue;
    const std::string where = o.key_path(name);
    if (!v->is_array() || v->size() != 2) o.fail(where, "must be [lo, hi], got " + harness::json_excerpt(*v));
    const harness::ScalarLimits lim = harness::scalar_limits(t);  // those of scenarios
    const double lo = o.as_number((*v)[0], where + "[0]", lim.lo, lim.hi);
    const double hi = o.as_number((*v)[1], where + "[1]", lim.lo, lim.hi);
    if (lo > hi) o.fail(where, "lo " + (*v)[0].dump() + " > hi " + (*v)[1].dump());
    cmd[static_cast<int>(t)] = {lo, hi};
  }
}

void read(Obj& root, TrainConfig& c) {
  long long seed = static_cast<long long>(c.seed);
  root.integer64("seed", seed, 0, std::numeric_limits<long long>::max());
  c.seed = static_cast<std::uint64_t>(seed);
  root.integer("threads", c.threads, 1, 256);
  long long total = c.total_steps;
  root.integer64("total_steps", total, 1, std::numeric_limits<long long>::max());
  c.total_steps = total;
  root.integer("log_every", c.log_every, 1, 1'000'000);
  root.integer("checkpoint_every", c.checkpoint_every, 1, 1'000'000);
  root.object("ppo", [&](Obj& o) {
    PpoConfig& p = c.ppo;
    o.integer("n_envs", p.n_envs, 1, 1 << 20);
    o.integer("rollout_steps", p.rollout_steps, 1, 100000);
    o.integer("epochs", p.epochs, 1, 1000);
    o.integer("minibatches", p.minibatches, 1, 1 << 20);
    per_task(o, "gamma", p.gamma, 0.0, 1.0);
    o.number("lambda", p.lambda, 0.0, 1.0);
    o.number("clip", p.loss.clip, 1e-6, 10.0);
    o.number("value_clip", p.loss.value_clip, 0.0, kBig);
    o.number("value_coef", p.loss.value_coef, 0.0, kBig);
    o.number("entropy_coef", p.loss.entropy_coef, -kBig, kBig);
    o.number("bounds_coef", p.loss.bounds_coef, 0.0, kBig);
    o.number("bound", p.loss.bound, 0.0, kBig);
    o.number("max_grad_norm", p.max_grad_norm, 0.0, kBig);
    o.boolean("normalize_value", p.normalize_value);
    o.number("reward_scale", p.reward_scale, 1e-12, kBig);
    o.number("termination_penalty", p.termination_penalty, 0.0, kBig);
    o.number("termination_penalty_ramp", p.termination_penalty_ramp, 0.0, 1.0);
    if (const json* v = o.find("min_action_std")) {  // a number, or {"thrust": f, "rates": r}
      const std::string where = o.key_path("min_action_std");
      if (v->is_number()) {
        p.min_action_std.thrust = p.min_action_std.rates = o.as_number(*v, where, 0.0, 2.0);
      } else if (v->is_object()) {
        Obj f(*v, where, o.file());
        f.number("thrust", p.min_action_std.thrust, 0.0, 2.0);
        f.number("rates", p.min_action_std.rates, 0.0, 2.0);
        f.finish();
      } else {
        o.fail(where, "must be a number or {\"thrust\": f, \"rates\": r}, got " + harness::json_excerpt(*v));
      }
    }
  });
  root.object("lr", [&](Obj& o) {
    std::string s;
    o.string("schedule", s);
    if (s == "adaptive_kl") c.lr.schedule = LrSchedule::adaptive_kl;
    else if (s == "linear") c.lr.schedule = LrSchedule::linear;
    else if (s == "constant") c.lr.schedule = LrSchedule::constant;
    else if (!s.empty()) o.fail(o.key_path("schedule"), "\"" + s + "\" is not one of adaptive_kl, linear, constant");
    o.number("initial", c.lr.initial, 0.0, 1.0);
    o.number("min", c.lr.min, 0.0, 1.0);
    o.number("max", c.lr.max, 0.0, 1.0);
    o.number("kl_target", c.lr.kl_target, 0.0, kBig);
    o.number("factor", c.lr.factor, 1.0, kBig);
  });
  root.object("curriculum", [&](Obj& o) {
    o.number("start", c.curriculum.start, 0.0, 1.0);
    o.number("end", c.curriculum.end, 0.0, 1.0);
    o.number("ramp_fraction", c.curriculum.ramp_fraction, 0.0, 1.0);
  });
  root.object("guide", [&](Obj& o) {
    o.number("coef", c.guide.coef, 0.0, kBig);
    o.number("until", c.guide.until, 1e-9, 100.0);
    per_task(o, "tasks", c.guide.tasks, 0.0, kBig);
  });
  root.object("tasks", [&](Obj& o) {
    harness::TrainTasks& t = c.tasks;
    per_task(o, "weights", t.weight, 0.0, kBig);
    o.object("commands", [&](Obj& s) { read_commands(s, t.cmd); });
    o.string("preset", c.preset);
    o.object("randomization", [&](Obj& s) {
      s.number("mass", t.dr.mass, 0.0, 0.9);
      s.number("inertia", t.dr.inertia, 0.0, 0.9);
      s.number("motor_f_max", t.dr.motor_f_max, 0.0, 0.9);
      s.number("motor_tau", t.dr.motor_tau, 0.0, 0.9);
      s.number("drag", t.dr.drag, 0.0, 0.9);
    });
    o.object("noise", [&](Obj& s) {
      s.number("p_m", t.noise.p_m, 0.0, 10.0);
      s.number("v_m_s", t.noise.v_m_s, 0.0, 10.0);
      s.number("omega_rad_s", t.noise.omega_rad_s, 0.0, 10.0);
      s.number("R", t.noise.R, 0.0, 1.0);
    });
    o.object("start", [&](Obj& s) {
      harness::StartRanges& r = t.start;
      s.number("hover_offset_m", r.hover_offset_m, 0.0, 100.0);
      s.number("hover_yaw_rad", r.hover_yaw_rad, 0.0, 3.141592653589793);
      s.number("tilt_rad", r.tilt_rad, 0.0, 3.141592653589793);
      s.number("speed_m_s", r.speed_m_s, 0.0, 100.0);
      s.number("rate_rad_s", r.rate_rad_s, 0.0, 100.0);
      s.number("motor_frac", r.motor_frac, 0.0, 1.0);
      s.number("anchor_xy_m", r.anchor_xy_m, 0.0, 1000.0);
      s.number("altitude_m", r.altitude_m, harness::kMinStartAltitudeM, 1000.0);
      s.number("altitude_jitter_m", r.altitude_jitter_m, 0.0, 100.0);
    });
    o.object("task_params", [&](Obj& s) {
      harness::TaskParams& p = t.task_params;
      s.number("horizon_s", p.horizon_s, 0.0, 3600.0);
      s.number("hover_pos_tol_m", p.hover_pos_tol_m, 0.0, 100.0);
      s.number("hover_att_tol_rad", p.hover_att_tol_rad, 0.0, 3.141592653589793);
      s.number("hover_settle_speed_m_s", p.hover_settle_speed_m_s, 0.0, 100.0);
      s.number("hover_settle_rate_rad_s", p.hover_settle_rate_rad_s, 0.0, 100.0);
      s.number("rotate_radius_m", p.rotate_radius_m, 1e-3, 100.0);
      s.number("rotate_radius_tol_m", p.rotate_radius_tol_m, 0.0, 100.0);
      s.number("flip_radius_m", p.flip_radius_m, 1e-3, 100.0);
      s.number("flip_angle_rad", p.flip_angle_rad, 0.0, 100.0);
      s.integer("flip_loops", p.flip_loops, 1, 100);
      s.number("roll_rate_rad_s", p.roll_rate_rad_s, 0.0, 100.0);
      s.number("roll_brake_1_s", p.roll_brake_1_s, 0.0, 100.0);
      s.number("roll_tol_rad", p.roll_tol_rad, 0.0, 100.0);
    });
  });
  root.object("agent", [&](Obj& o) {
    // what an agent file may hold (policies/agent.h): a larger net would train and then
    // not load back
    o.integer("hidden", c.agent.hidden, 1, kMaxAgentWidth);
    o.integer("layers", c.agent.layers, 1, kMaxAgentLayers);
    o.integer("film_hidden", c.agent.film_hidden, 1, kMaxAgentWidth);
    o.number("init_log_std", c.agent.init_log_std, -20.0, 5.0);
    o.boolean("mirror", c.agent.mirror);
  });
}

json per_task_json(const std::array<double, harness::kTaskCount>& v) {
  json j = json::object();
  for (harness::Task t : harness::kAllTasks) j[std::string(harness::to_string(t))] = v[static_cast<int>(t)];
  return j;
}

const char* schedule_name(LrSchedule s) {
  switch (s) {
    case LrSchedule::adaptive_kl: return "adaptive_kl";
    case LrSchedule::linear: return "linear";
    case LrSchedule::constant: return "constant";
  }
  return "?";
}

}  // namespace

TrainConfig train_config_from_json_text(const std::string& text, const std::string& source,
                                        const std::string& key_prefix) {
  json j = harness::parse_json_checked<TrainConfigError>(text, source);
  TrainConfig c;
  Obj root(j, key_prefix, source);
  read(root, c);
  root.finish();
  const std::string prefix = key_prefix.empty() ? "" : key_prefix + ".";
  try {
    c.tasks.nominal = physics::preset(c.preset);
  } catch (const std::exception& e) {
    throw TrainConfigError(source + ": " + prefix + "tasks.preset: " + e.what());
  }
  // the weakest drone randomisation can draw (curriculum level 1) must still fly, as in a
  // scenario (harness/scenario_json.cpp): else a long run dies at a random episode
  const double twr = physics::thrust_to_weight(c.tasks.nominal);
  const double worst = twr * (1 - c.tasks.dr.motor_f_max) / (1 + c.tasks.dr.mass);
  constexpr double kMinTwr = 1.2;
  if (worst < kMinTwr) {
    std::ostringstream os;
    os << source << ": " << prefix << "tasks.randomization: the weakest drone drawn (mass +" << 100 * c.tasks.dr.mass
       << " %, motor_f_max -" << 100 * c.tasks.dr.motor_f_max << " %) has thrust-to-weight " << worst << ", below "
       << kMinTwr;
    throw TrainConfigError(os.str());
  }
  try {
    validate(c);
  } catch (const TrainConfigError& e) {
    throw TrainConfigError(source + ": " + (key_prefix.empty() ? "" : key_prefix + ".") + e.what());
  }
  return c;
}

std::string read_train_config_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TrainConfigError(path + ": cannot open the training config");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TrainConfig load_train_config(const std::string& path) {
  return train_config_from_json_text(read_train_config_text(path), path);
}

std::string canonical_train_config_text(const std::string& text, const std::string& source) {
  return train_config_to_json_text(train_config_from_json_text(text, source));
}

std::string train_config_to_json_text(const TrainConfig& c) {
  json j;
  j["seed"] = c.seed;
  j["threads"] = c.threads;
  j["total_steps"] = c.total_steps;
  j["log_every"] = c.log_every;
  j["checkpoint_every"] = c.checkpoint_every;
  const PpoConfig& p = c.ppo;
  j["ppo"] = {{"n_envs", p.n_envs},
              {"rollout_steps", p.rollout_steps},
              {"epochs", p.epochs},
              {"minibatches", p.minibatches},
              {"gamma", per_task_json(p.gamma)},
              {"lambda", p.lambda},
              {"clip", p.loss.clip},
              {"value_clip", p.loss.value_clip},
              {"value_coef", p.loss.value_coef},
              {"entropy_coef", p.loss.entropy_coef},
              {"bounds_coef", p.loss.bounds_coef},
              {"bound", p.loss.bound},
              {"max_grad_norm", p.max_grad_norm},
              {"normalize_value", p.normalize_value},
              {"reward_scale", p.reward_scale},
              {"termination_penalty", p.termination_penalty},
              {"termination_penalty_ramp", p.termination_penalty_ramp}};
  // written only when on (a run without it renders as before the option existed, so its
  // checkpoints and campaign records still compare equal), and then always as the object,
  // so that a stage's {"rates": r} merges over the shared thrust floor instead of replacing it
  if (p.min_action_std.on())
    j["ppo"]["min_action_std"] = {{"thrust", p.min_action_std.thrust}, {"rates", p.min_action_std.rates}};
  j["lr"] = {{"schedule", schedule_name(c.lr.schedule)}, {"initial", c.lr.initial},
             {"min", c.lr.min},  {"max", c.lr.max}, {"kl_target", c.lr.kl_target},
             {"factor", c.lr.factor}};
  j["curriculum"] = {{"start", c.curriculum.start},
                     {"end", c.curriculum.end},
                     {"ramp_fraction", c.curriculum.ramp_fraction}};
  j["guide"] = {{"coef", c.guide.coef}, {"until", c.guide.until}, {"tasks", per_task_json(c.guide.tasks)}};
  const harness::TrainTasks& t = c.tasks;
  json cmd = json::object();
  for (harness::Task k : harness::kAllTasks) {
    const auto& r = t.cmd[static_cast<int>(k)];
    cmd[std::string(harness::to_string(k))] = {r.lo, r.hi};
  }
  const harness::StartRanges& s = t.start;
  const harness::TaskParams& tp = t.task_params;
  j["tasks"] = {
      {"weights", per_task_json(t.weight)},
      {"commands", cmd},
      {"preset", c.preset},
      {"randomization",
       {{"mass", t.dr.mass},
        {"inertia", t.dr.inertia},
        {"motor_f_max", t.dr.motor_f_max},
        {"motor_tau", t.dr.motor_tau},
        {"drag", t.dr.drag}}},
      {"noise",
       {{"p_m", t.noise.p_m}, {"v_m_s", t.noise.v_m_s}, {"omega_rad_s", t.noise.omega_rad_s}, {"R", t.noise.R}}},
      {"start",
       {{"hover_offset_m", s.hover_offset_m},
        {"hover_yaw_rad", s.hover_yaw_rad},
        {"tilt_rad", s.tilt_rad},
        {"speed_m_s", s.speed_m_s},
        {"rate_rad_s", s.rate_rad_s},
        {"motor_frac", s.motor_frac},
        {"anchor_xy_m", s.anchor_xy_m},
        {"altitude_m", s.altitude_m},
        {"altitude_jitter_m", s.altitude_jitter_m}}},
      {"task_params",
       {{"horizon_s", tp.horizon_s},
        {"hover_pos_tol_m", tp.hover_pos_tol_m},
        {"hover_att_tol_rad", tp.hover_att_tol_rad},
        {"hover_settle_speed_m_s", tp.hover_settle_speed_m_s},
        {"hover_settle_rate_rad_s", tp.hover_settle_rate_rad_s},
        {"rotate_radius_m", tp.rotate_radius_m},
        {"rotate_radius_tol_m", tp.rotate_radius_tol_m},
        {"flip_radius_m", tp.flip_radius_m},
        {"flip_angle_rad", tp.flip_angle_rad},
        {"flip_loops", tp.flip_loops},
        {"roll_rate_rad_s", tp.roll_rate_rad_s},
        {"roll_brake_1_s", tp.roll_brake_1_s},
        {"roll_tol_rad", tp.roll_tol_rad}}}};
  j["agent"] = {{"hidden", c.agent.hidden},
                {"layers", c.agent.layers},
                {"film_hidden", c.agent.film_hidden},
                {"init_log_std", c.agent.init_log_std},
                {"mirror", c.agent.mirror}};
  return j.dump(2) + "\n";
}

}  // namespace gear::policies
