// JSON form of the regression baseline. Strict: unknown keys, missing keys, wrong types
// and out-of-range values are refused with file, key and value in the message.
//
// {
//   "format": "gear-baseline", "version": 1,
//   "scenarios": ["scenarios/smoke/hover.json", ...],
//   "policies": ["geometric", ...],
//   "sha256": {"policies/x/policy": "<hex>", ...},            (optional: each policy file's)
//   "entries": [{"policy": "geometric", "task": "hover", "split": "all",
//                "episodes": 64, "successes": 64, "success_rate": 1.0}, ...]
// }
// success_rate is optional and must equal successes/episodes; "entries" may not be empty,
// and every listed policy needs at least one.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "harness/json_limits.h"
#include "metrics/regression.h"

namespace gear::metrics {
namespace {

using nlohmann::json;
constexpr int kVersion = 1;

[[noreturn]] void fail(const std::string& path, const std::string& key, const std::string& why) {
  throw std::runtime_error(path + ": " + key + ": " + why);
}

void only_keys(const std::string& path, const std::string& where, const json& j,
               std::initializer_list<const char*> allowed) {
  if (const auto k = harness::first_unknown_key(j, allowed)) {
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    fail(path, where + *k, "unknown key (allowed: " + list + ")");
  }
}

const json& need(const std::string& path, const std::string& where, const json& j,
                 const std::string& key) {
  if (!j.contains(key)) fail(path, where + key, "missing");
  return j.at(key);
}

std::vector<std::string> string_list(const std::string& path, const std::string& key,
                                     const json& j) {
  if (!j.is_array()) fail(path, key, "expected a list of strings, got " + harness::json_excerpt(j));
  std::vector<std::string> out;
  for (const auto& s : j) {
    if (!s.is_string()) fail(path, key, "expected a string, got " + harness::json_excerpt(s));
    out.push_back(s.get<std::string>());
  }
  return out;
}

int count(const std::string& path, const std::string& key, const json& j) {
  if (!j.is_number_integer() || j.get<long long>() < 0 || j.get<long long>() > 1 << 30)
    fail(path, key, "expected an integer in [0, 2^30], got " + harness::json_excerpt(j));
  return j.get<int>();
}

Split split_from(const std::string& path, const std::string& key, const json& j) {
  if (j.is_string())
    for (Split s : kAllSplits)
      if (to_string(s) == j.get<std::string>()) return s;
  fail(path, key, "expected one of \"id\", \"ood\", \"all\", got " + harness::json_excerpt(j));
}

}  // namespace

Baseline load_baseline(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open baseline file");
  std::ostringstream text;
  text << in.rdbuf();
  json j = harness::parse_json_checked<std::runtime_error>(text.str(), path);
  if (!j.is_object()) fail(path, "(top level)", "expected an object");
  only_keys(path, "", j, {"format", "version", "scenarios", "policies", "sha256", "entries", "note"});
  if (need(path, "", j, "format") != "gear-baseline")
    fail(path, "format", "expected \"gear-baseline\", got " + harness::json_excerpt(j["format"]));
  if (need(path, "", j, "version") != kVersion)
    fail(path, "version", "expected " + std::to_string(kVersion) + ", got " + harness::json_excerpt(j["version"]));
  if (j.contains("note") && !j["note"].is_string()) fail(path, "note", "expected a string");

  Baseline b;
  b.path = path;
  b.scenarios = string_list(path, "scenarios", need(path, "", j, "scenarios"));
  b.policies = string_list(path, "policies", need(path, "", j, "policies"));
  if (b.scenarios.empty()) fail(path, "scenarios", "needs at least one scenario");
  if (j.contains("sha256")) {
    const json& h = j["sha256"];
    if (!h.is_object()) fail(path, "sha256", "expected an object of policy file -> sha256");
    for (auto it = h.begin(); it != h.end(); ++it) {
      if (std::find(b.policies.begin(), b.policies.end(), it.key()) == b.policies.end())
        fail(path, "sha256." + it.key(), "is not in \"policies\"");
      if (!it->is_string() || it->get<std::string>().size() != 64)
        fail(path, "sha256." + it.key(), "expected 64 hex digits, got " + harness::json_excerpt(*it));
      b.sha256[it.key()] = it->get<std::string>();
    }
  }
  const json& entries = need(path, "", j, "entries");
  if (!entries.is_array()) fail(path, "entries", "expected a list");
  if (entries.empty()) fail(path, "entries", "is empty: a baseline that checks nothing would always pass");
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const json& e = entries[i];
    const std::string where = "entries[" + std::to_string(i) + "].";
    if (!e.is_object()) fail(path, where, "expected an object");
    only_keys(path, where, e, {"policy", "task", "split", "episodes", "successes", "success_rate"});
    BaselineEntry be;
    const json& pol = need(path, where, e, "policy");
    if (!pol.is_string()) fail(path, where + "policy", "expected a string, got " + harness::json_excerpt(pol));
    be.policy = pol.get<std::string>();
    bool listed = false;
    for (const auto& p : b.policies) listed = listed || p == be.policy;
    if (!listed) fail(path, where + "policy", "\"" + be.policy + "\" is not in \"policies\"");
    const json& task = need(path, where, e, "task");
    if (!task.is_string()) fail(path, where + "task", "expected a string, got " + harness::json_excerpt(task));
    try {
      be.task = harness::task_from_string(task.get<std::string>());
    } catch (const std::invalid_argument& err) {
      fail(path, where + "task", err.what());
    }
    be.split = split_from(path, where + "split", need(path, where, e, "split"));
    be.episodes = count(path, where + "episodes", need(path, where, e, "episodes"));
    be.successes = count(path, where + "successes", need(path, where, e, "successes"));
    if (be.episodes < 1) fail(path, where + "episodes", "must be >= 1");
    if (be.successes > be.episodes)
      fail(path, where + "successes",
           std::to_string(be.successes) + " exceeds episodes " + std::to_string(be.episodes));
    if (e.contains("success_rate")) {
      const json& r = e["success_rate"];
      if (!r.is_number() || std::abs(r.get<double>() - double(be.successes) / be.episodes) > 1e-9)
        fail(path, where + "success_rate",
             harness::json_excerpt(r) + " is not successes/episodes = " + std::to_string(be.successes) + "/" +
                 std::to_string(be.episodes));
    }
    for (std::size_t k = 0; k < b.entries.size(); ++k) {
      const BaselineEntry& o = b.entries[k];
      if (o.policy == be.policy && o.task == be.task && o.split == be.split)
        fail(path, where.substr(0, where.size() - 1),
             "repeats entries[" + std::to_string(k) + "] (same policy, task and split)");
    }
    b.entries.push_back(be);
  }
  // a listed policy without entries is checked for nothing: its file could go unnoticed
  for (std::size_t i = 0; i < b.policies.size(); ++i) {
    bool has = false;
    for (const BaselineEntry& e : b.entries) has = has || e.policy == b.policies[i];
    if (!has) fail(path, "policies[" + std::to_string(i) + "]", "\"" + b.policies[i] + "\" has no entries");
  }
  return b;
}

void save_baseline(const Baseline& b, const std::string& path) {
  json j;
  j["format"] = "gear-baseline";
  j["version"] = kVersion;
  j["note"] = "written by gear check --update; success_rate is informative, successes/episodes decide";
  j["scenarios"] = b.scenarios;
  j["policies"] = b.policies;
  if (!b.sha256.empty()) j["sha256"] = b.sha256;
  j["entries"] = json::array();
  for (const auto& e : b.entries)
    j["entries"].push_back({{"policy", e.policy},
                            {"task", std::string(harness::to_string(e.task))},
                            {"split", std::string(to_string(e.split))},
                            {"episodes", e.episodes},
                            {"successes", e.successes},
                            {"success_rate", double(e.successes) / e.episodes}});
  // write then rename so a failed write never leaves a truncated baseline
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(tmp + ": cannot write baseline");
    out << j.dump(2) << "\n";
    if (!out) throw std::runtime_error(tmp + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot replace baseline");
  }
}

}  // namespace gear::metrics
