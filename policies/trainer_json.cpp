// Trainer checkpoints (policies/trainer.h): dir/agent is the agent's own file (weights,
// normaliser, Adam state); dir/trainer.json holds the counters, learning rate, value
// statistics, the row in progress and the log so far. Doubles round-trip exactly through
// nlohmann's shortest representation; NaN is written as null.
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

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
      json c = j.at("config");
      c.erase("total_steps");
      return c;
    }());
    if (!diff.empty()) {
      throw std::runtime_error("config." + diff + " differs from the run being resumed");
    }
    auto t = std::unique_ptr<Trainer>(new Trainer(config, load_agent((fs::path(dir) / "agent").string())));
    t->iteration_ = j.at("iteration").get<std::int64_t>();
    t->steps_ = j.at("steps").get<std::int64_t>();
    t->lr_ = j.at("lr").get<double>();
    t->wall_s_ = t->wall_base_s_ = j.at("wall_s").get<double>();
    t->curriculum_ = j.at("curriculum").get<double>();
    if (t->iteration_ % config.checkpoint_every != 0) {
      throw std::runtime_error("iteration: " + std::to_string(t->iteration_) +
                               " is not a segment start (checkpoint_every " +
                               std::to_string(config.checkpoint_every) + ")");
    }
    const json& stats = j.at("value_stats");
    if (!stats.is_array() || stats.size() != t->value_stats_.size()) throw std::runtime_error("value_stats: wrong size");
    for (std::size_t k = 0; k < t->value_stats_.size(); ++k) {
      t->value_stats_[k] = RunningMeanStd{stats[k].at(0).get<double>(), stats[k].at(1).get<double>(),
                                          stats[k].at(2).get<double>()};
    }
    const json& a = j.at("accum");
    Accum& acc = *t->accum_;
    acc.iterations = a.at("iterations").get<std::int64_t>();
    acc.steps = a.at("steps").get<std::int64_t>();
    acc.minibatches = a.at("minibatches").get<std::int64_t>();
    acc.rollout_s = a.at("rollout_s").get<double>();
    acc.update_s = a.at("update_s").get<double>();
    acc.cpu_s = a.at("cpu_s").get<double>();
    acc.policy = a.at("policy").get<double>();
    acc.value = a.at("value").get<double>();
    acc.entropy = a.at("entropy").get<double>();
    acc.kl = a.at("kl").get<double>();
    acc.clip_frac = a.at("clip_frac").get<double>();
    acc.grad_norm = a.at("grad_norm").get<double>();
    acc.action_std = a.at("action_std").get<double>();
    acc.guide = a.contains("guide") ? a.at("guide").get<double>() : 0.0;
    arr(a.at("episodes"), acc.episodes);
    arr(a.at("ret"), acc.ret);
    arr(a.at("success"), acc.success);
    arr(a.at("length"), acc.length);
    arr(a.at("error"), acc.error);
    for (const json& r : j.at("log")) t->log_.push_back(row_from_json(r));
    return t;
  } catch (const json::exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
}

}  // namespace gear::policies
