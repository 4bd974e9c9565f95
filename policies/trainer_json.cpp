// Trainer checkpoints (policies/trainer.h): dir/agent is the agent's own file (weights,
// normaliser, Adam state); dir/trainer.json holds the counters, learning rate, value
// statistics, the row in progress and the log so far. Doubles round-trip exactly through
// nlohmann's shortest representation; NaN is written as null.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "harness/json_limits.h"
#include "policies/trainer.h"
#include "policies/trainer_internal.h"

namespace gear::policies {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "gear-trainer-checkpoint-1";

json num(double x) { return std::isnan(x) ? json(nullptr) : json(x); }
double num(const json& j) { return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>(); }

template <class T>
json arr(const std::array<T, harness::kTaskCount>& a) {
  json j = json::array();
  for (const T& x : a) {
    if constexpr (std::is_floating_point_v<T>) j.push_back(num(x));
    else j.push_back(x);
  }
  return j;
}
template <class T>
void arr(const json& j, std::array<T, harness::kTaskCount>& a) {
  if (!j.is_array() || j.size() != a.size()) throw std::runtime_error("per-task array of wrong size");
  for (std::size_t k = 0; k < a.size(); ++k) {
    if constexpr (std::is_floating_point_v<T>) a[k] = num(j[k]);
    else a[k] = j[k].get<T>();
  }
}

json row_json(const TrainLogRow& r) {
  return {{"iteration", r.iteration}, {"steps", r.steps},          {"wall_s", num(r.wall_s)},
          {"sps", num(r.sps)},        {"rollout_s", num(r.rollout_s)}, {"update_s", num(r.update_s)}, {"cpu_s", num(r.cpu_s)},
          {"lr", num(r.lr)},          {"curriculum", num(r.curriculum)}, {"policy_loss", num(r.policy_loss)},
          {"value_loss", num(r.value_loss)}, {"entropy", num(r.entropy)}, {"kl", num(r.kl)},
          {"clip_frac", num(r.clip_frac)},   {"grad_norm", num(r.grad_norm)},
          {"action_std", num(r.action_std)}, {"guide_loss", num(r.guide_loss)}, {"ret", arr(r.ret)}, {"success", arr(r.success)},
          {"length", arr(r.length)},         {"error", arr(r.error)}, {"episodes", arr(r.episodes)}};
}

TrainLogRow row_from_json(const json& j) {
  TrainLogRow r;
  r.iteration = j.at("iteration").get<std::int64_t>();
  r.steps = j.at("steps").get<std::int64_t>();
  r.wall_s = num(j.at("wall_s"));
  r.sps = num(j.at("sps"));
  r.rollout_s = num(j.at("rollout_s"));
  r.update_s = num(j.at("update_s"));
  r.cpu_s = num(j.at("cpu_s"));
  r.lr = num(j.at("lr"));
  r.curriculum = num(j.at("curriculum"));
  r.policy_loss = num(j.at("policy_loss"));
  r.value_loss = num(j.at("value_loss"));
  r.entropy = num(j.at("entropy"));
  r.kl = num(j.at("kl"));
  r.clip_frac = num(j.at("clip_frac"));
  r.grad_norm = num(j.at("grad_norm"));
  r.action_std = num(j.at("action_std"));
  // absent from checkpoints written before it was saved: those rows had it lost anyway
  r.guide_loss = j.contains("guide_loss") ? num(j.at("guide_loss")) : 0.0;
  arr(j.at("ret"), r.ret);
  arr(j.at("success"), r.success);
  arr(j.at("length"), r.length);
  arr(j.at("error"), r.error);
  arr(j.at("episodes"), r.episodes);
  return r;
}

// the config minus what may change between the parts of one run
json comparable_config(const TrainConfig& c) {
  json j = json::parse(train_config_to_json_text(c));
  j.erase("total_steps");
  return j;
}

std::string first_difference(const json& a, const json& b, const std::string& path = "") {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string p = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key())) return p;
      const std::string d = first_difference(*it, b[it.key()], p);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) return path.empty() ? it.key() : path + "." + it.key();
    return "";
  }
  return a == b ? "" : (path.empty() ? "<root>" : path);
}

// reads of the checkpoint's fields: a wrong type or a value outside what a run writes
// names the key (the run is left untouched: resume throws before anything is written)
[[noreturn]] void bad(const std::string& key, const std::string& why) { throw std::runtime_error(key + ": " + why); }

const json& field(const json& o, const std::string& key, const std::string& path) {
  if (!o.is_object()) bad(path.empty() ? "<root>" : path, "expected an object");
  const std::string name = path.empty() ? key : path + "." + key;
  if (!o.contains(key)) bad(name, "missing");
  return o.at(key);
}

std::int64_t int_field(const json& o, const std::string& key, const std::string& path = "") {
  const json& v = field(o, key, path);
  if (!v.is_number_integer()) bad(path.empty() ? key : path + "." + key, "expected an integer, found " + v.dump());
  return v.get<std::int64_t>();
}

double real_field(const json& o, const std::string& key, const std::string& path = "") {
  const json& v = field(o, key, path);
  if (!v.is_number()) bad(path.empty() ? key : path + "." + key, "expected a number, found " + v.dump());
  return v.get<double>();
}

void only_keys(const json& o, std::initializer_list<const char*> keys, const std::string& path) {
  if (const auto k = harness::first_unknown_key(o, keys)) bad(path.empty() ? *k : path + "." + *k, "unknown key");
}

}  // namespace

void Trainer::save_checkpoint(const std::string& dir) const {
  const fs::path final_dir(dir), tmp = fs::path(dir + ".tmp"), old = fs::path(dir + ".old");
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  agent_->save((tmp / "agent").string());
  const Accum& a = *accum_;
  json j;
  j["format"] = kFormat;
  j["config"] = json::parse(train_config_to_json_text(config_));
  j["iteration"] = iteration_;
  j["steps"] = steps_;
  j["lr"] = lr_;
  j["wall_s"] = wall_s_;
  j["curriculum"] = curriculum_;
  json stats = json::array();
  for (const RunningMeanStd& s : value_stats_) stats.push_back({s.mean, s.var, s.count});
  j["value_stats"] = stats;
  j["accum"] = {{"iterations", a.iterations}, {"steps", a.steps},         {"minibatches", a.minibatches},
                {"rollout_s", a.rollout_s},   {"update_s", a.update_s},   {"cpu_s", a.cpu_s},  {"policy", a.policy},
                {"value", a.value},           {"entropy", a.entropy},     {"kl", a.kl},
                {"clip_frac", a.clip_frac},   {"grad_norm", a.grad_norm}, {"action_std", a.action_std},
                {"guide", a.guide},           {"episodes", arr(a.episodes)}, {"ret", arr(a.ret)},       {"success", arr(a.success)},
                {"length", arr(a.length)},    {"error", arr(a.error)}};
  json rows = json::array();
  for (const TrainLogRow& r : log_) rows.push_back(row_json(r));
  j["log"] = rows;
  {
    std::ofstream out(tmp / "trainer.json", std::ios::binary);
    out << j.dump(1) << "\n";
    if (!out) throw std::runtime_error("cannot write " + (tmp / "trainer.json").string());
  }
  // swap in the new checkpoint; a crash in between leaves dir or dir.old intact
  fs::remove_all(old);
  if (fs::exists(final_dir)) fs::rename(final_dir, old);
  fs::rename(tmp, final_dir);
  fs::remove_all(old);
}

void Trainer::recover_checkpoint(const std::string& dir) {
  // save_checkpoint moves dir to dir.old before moving the new one in: a crash between
  // the two renames leaves only dir.old, which is the last complete checkpoint
  const fs::path final_dir(dir), old = fs::path(dir + ".old");
  if (!fs::exists(final_dir) && fs::exists(old / "trainer.json")) fs::rename(old, final_dir);
}

std::unique_ptr<Trainer> Trainer::resume(const TrainConfig& config, const std::string& dir) {
  const std::string file = (fs::path(dir) / "trainer.json").string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file + ": cannot open the trainer checkpoint");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(file + ": not valid JSON: " + e.what());
  }
  try {
    if (j.at("format").get<std::string>() != kFormat) {
      throw std::runtime_error("format: \"" + j.at("format").get<std::string>() + "\", expected \"" + kFormat + "\"");
    }
    // the run's config must be the one the checkpoint was made with (total_steps may grow)
    const std::string diff = first_difference(comparable_config(config), [&] {
      json c = json::parse(canonical_train_config_text(j.at("config").dump(), "config"));
      c.erase("total_steps");
      return c;
    }());
    if (!diff.empty()) {
      throw std::runtime_error("config." + diff + " differs from the run being resumed");
    }
    only_keys(j, {"format", "config", "iteration", "steps", "lr", "wall_s", "curriculum", "value_stats", "accum", "log"}, "");
    // the counters a run writes: steps = iteration x steps_per_iteration, at most the
    // iterations of the checkpoint's own budget, a segment start
    const std::int64_t per = config.steps_per_iteration();
    const std::int64_t budget = int_field(field(j, "config", ""), "total_steps", "config");
    const std::int64_t iteration = int_field(j, "iteration");
    if (iteration < 0 || iteration > (budget + per - 1) / per)
      bad("iteration", std::to_string(iteration) + " is outside 0 … " + std::to_string((budget + per - 1) / per) +
                           " (the iterations of config.total_steps " + std::to_string(budget) + ")");
    if (iteration % config.checkpoint_every != 0) {
      bad("iteration", std::to_string(iteration) + " is not a segment start (checkpoint_every " +
                           std::to_string(config.checkpoint_every) + ")");
    }
    const std::int64_t steps = int_field(j, "steps");
    if (steps != iteration * per)
      bad("steps", std::to_string(steps) + " is not iteration " + std::to_string(iteration) + " x " +
                       std::to_string(per) + " steps per iteration");
    const double lr = real_field(j, "lr"), wall_s = real_field(j, "wall_s"), curriculum = real_field(j, "curriculum");
    if (!std::isfinite(lr) || lr < 0) bad("lr", "must be a finite number >= 0, found " + std::to_string(lr));
    if (!std::isfinite(wall_s) || wall_s < 0) bad("wall_s", "must be a finite number >= 0, found " + std::to_string(wall_s));
    const double c_lo = std::min(config.curriculum.start, config.curriculum.end);
    const double c_hi = std::max(config.curriculum.start, config.curriculum.end);
    if (!(curriculum >= c_lo - 1e-12 && curriculum <= c_hi + 1e-12))
      bad("curriculum", std::to_string(curriculum) + " is outside the config's curriculum start … end");

    auto t = std::unique_ptr<Trainer>(new Trainer(config, load_agent((fs::path(dir) / "agent").string())));
    t->iteration_ = iteration;
    t->steps_ = steps;
    t->lr_ = lr;
    t->wall_s_ = t->wall_base_s_ = wall_s;
    t->curriculum_ = curriculum;
    const json& stats = field(j, "value_stats", "");
    if (!stats.is_array() || stats.size() != t->value_stats_.size()) bad("value_stats", "wrong size");
    for (std::size_t k = 0; k < t->value_stats_.size(); ++k) {
      const std::string at = "value_stats[" + std::to_string(k) + "]";
      if (!stats[k].is_array() || stats[k].size() != 3) bad(at, "expected [mean, var, count]");
      for (const json& x : stats[k])
        if (!x.is_number() || !std::isfinite(x.get<double>())) bad(at, "expected finite numbers, found " + stats[k].dump());
      t->value_stats_[k] = RunningMeanStd{stats[k][0].get<double>(), stats[k][1].get<double>(), stats[k][2].get<double>()};
      if (t->value_stats_[k].var < 0 || t->value_stats_[k].count < 0) bad(at, "negative var or count");
    }
    const json& a = field(j, "accum", "");
    only_keys(a, {"iterations", "steps", "minibatches", "rollout_s", "update_s", "cpu_s", "policy", "value",
                  "entropy", "kl", "clip_frac", "grad_norm", "action_std", "guide", "episodes", "ret",
                  "success", "length", "error"}, "accum");
    Accum& acc = *t->accum_;
    acc.iterations = int_field(a, "iterations", "accum");
    acc.steps = int_field(a, "steps", "accum");
    acc.minibatches = int_field(a, "minibatches", "accum");
    if (acc.iterations < 0 || acc.iterations > iteration || acc.steps != acc.iterations * per || acc.minibatches < 0)
      bad("accum", "iterations / steps / minibatches are not those of a row in progress");
    acc.rollout_s = real_field(a, "rollout_s", "accum");
    acc.update_s = real_field(a, "update_s", "accum");
    acc.cpu_s = real_field(a, "cpu_s", "accum");
    acc.policy = real_field(a, "policy", "accum");
    acc.value = real_field(a, "value", "accum");
    acc.entropy = real_field(a, "entropy", "accum");
    acc.kl = real_field(a, "kl", "accum");
    acc.clip_frac = real_field(a, "clip_frac", "accum");
    acc.grad_norm = real_field(a, "grad_norm", "accum");
    acc.action_std = real_field(a, "action_std", "accum");
    acc.guide = a.contains("guide") ? real_field(a, "guide", "accum") : 0.0;
    const auto per_task = [&](const char* k, auto& dst) {
      const json& v = field(a, k, "accum");
      try {
        arr(v, dst);
      } catch (const std::exception& e) {
        bad(std::string("accum.") + k, e.what());
      }
    };
    per_task("episodes", acc.episodes);
    per_task("ret", acc.ret);
    per_task("success", acc.success);
    per_task("length", acc.length);
    per_task("error", acc.error);
    // the log so far: rows of increasing iterations up to the checkpoint's, steps as above
    const json& log = field(j, "log", "");
    if (!log.is_array()) bad("log", "expected an array of rows");
    std::int64_t last = 0;
    for (std::size_t i = 0; i < log.size(); ++i) {
      const std::string at = "log[" + std::to_string(i) + "]";
      TrainLogRow r;
      try {
        r = row_from_json(log[i]);
      } catch (const json::exception& e) {
        bad(at, e.what());
      }
      if (r.iteration <= last || r.iteration > iteration || r.steps != r.iteration * per)
        bad(at, "iteration " + std::to_string(r.iteration) + " / steps " + std::to_string(r.steps) +
                    " do not follow the row before (iteration " + std::to_string(last) + ") up to the checkpoint's");
      last = r.iteration;
      t->log_.push_back(r);
    }
    return t;
  } catch (const json::exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
}

}  // namespace gear::policies
