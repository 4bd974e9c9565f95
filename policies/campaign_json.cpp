// JSON for Campaign (policies/campaign.h): a strict reader naming the file and key of
// every fault; the recipe and every scenario of the suite are loaded here, so a campaign
// that would fail hours into training fails before the first run.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "harness/json_limits.h"
#include "harness/scenario.h"
#include "harness/sha256.h"
#include "policies/agent.h"
#include "policies/campaign.h"
#include "policies/train_recipe.h"

namespace gear::policies {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& file, const std::string& key, const std::string& what) {
  throw CampaignError(file + ": " + key + ": " + what);
}

std::string excerpt(const json& v) { return harness::json_excerpt(v, 60); }

std::vector<std::string> strings(const json& j, const std::string& key, const std::string& file) {
  if (!j.contains(key)) fail(file, key, "required");
  const json& v = j.at(key);
  if (!v.is_array()) fail(file, key, "must be a list of strings, got " + excerpt(v));
  if (v.empty()) fail(file, key, "the list is empty");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_string()) fail(file, key + "[" + std::to_string(i) + "]", "must be a string, got " + excerpt(v[i]));
    out.push_back(v[i].get<std::string>());
  }
  return out;
}

// policies_dir and work_dir: apart (publishing replaces a run's folder, which would take
// the work run's checkpoint and snapshots with it), neither the working directory nor a
// folder above it, and creatable (no file on the way)
void check_dirs(const Campaign& c, const std::string& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto norm = [&](const std::string& d) {
    fs::path p = fs::weakly_canonical(fs::absolute(d), ec).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();
    return p;
  };
  const auto within = [](const fs::path& inner, const fs::path& outer) {  // inner == outer or below it
    const auto [o_end, i_it] = std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end());
    return o_end == outer.end();
  };
  const fs::path cwd = norm(fs::current_path(ec).string());
  const fs::path pol = norm(c.policies_dir), work = norm(c.work_dir);
  struct Dir {
    const char* key;
    const std::string& value;
    fs::path path;
  };
  for (const Dir& d : {Dir{"policies_dir", c.policies_dir, pol}, Dir{"work_dir", c.work_dir, work}}) {
    const auto& [key, value, dir] = d;
    if (within(cwd, dir)) fail(file, key, "\"" + value + "\" is the working directory or a folder above it");
    for (fs::path up = dir; !up.empty(); up = up.parent_path()) {
      if (fs::exists(up, ec)) {
        if (!fs::is_directory(up, ec)) fail(file, key, "\"" + value + "\": " + up.string() + " is not a directory");
        break;
      }
      if (up == up.parent_path()) break;
    }
  }
  if (within(pol, work) || within(work, pol))
    fail(file, "work_dir", "\"" + c.work_dir + "\" and policies_dir \"" + c.policies_dir +
                               "\" overlap (publishing a run would remove its work folder)");
}

}  // namespace

std::vector<CampaignRun> Campaign::runs() const {
  std::vector<CampaignRun> out;
  for (std::uint64_t s : seeds)
    for (const std::string& v : variants) out.push_back({v, s});
  return out;
}

std::string Campaign::policy_dir(const CampaignRun& r) const {
  return (std::filesystem::path(policies_dir) / r.variant / ("seed" + std::to_string(r.seed))).string();
}

std::string Campaign::work_run_dir(const CampaignRun& r) const {
  return (std::filesystem::path(work_dir) / r.variant / ("seed" + std::to_string(r.seed))).string();
}

Campaign load_campaign(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CampaignError(path + ": cannot open the campaign file");
  std::ostringstream ss;
  ss << in.rdbuf();
  json j = harness::parse_json_checked<CampaignError>(ss.str(), path);
  if (!j.is_object()) fail(path, "<root>", "must be an object");
  const std::set<std::string> known{"name",  "description", "variants", "seeds",        "recipe",
                                    "suite", "episodes",    "threads",  "policies_dir", "work_dir"};
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!known.count(it.key())) {
      fail(path, it.key(),
           "unknown key (allowed: name, description, variants, seeds, recipe, suite, episodes, threads, "
           "policies_dir, work_dir)");
    }
  }
  Campaign c;
  c.path = path;
  c.sha256 = harness::sha256_file(path);
  auto str = [&](const char* key, std::string& out, bool required) {
    if (!j.contains(key)) {
      if (required) fail(path, key, "required");
      return;
    }
    if (!j[key].is_string() || j[key].get<std::string>().empty()) {
      fail(path, key, "must be a non-empty string, got " + excerpt(j[key]));
    }
    out = j[key].get<std::string>();
  };
  str("name", c.name, true);
  str("description", c.description, false);
  str("recipe", c.recipe, true);
  str("policies_dir", c.policies_dir, false);
  str("work_dir", c.work_dir, false);

  std::set<std::string> known_variants;
  for (const VariantInfo& v : policies::variants()) known_variants.insert(v.name);
  c.variants = strings(j, "variants", path);
  std::set<std::string> seen;
  for (std::size_t i = 0; i < c.variants.size(); ++i) {
    const std::string at = "variants[" + std::to_string(i) + "]";
    if (!known_variants.count(c.variants[i])) fail(path, at, "\"" + c.variants[i] + "\" is not a variant (gear variants)");
    if (!seen.insert(c.variants[i]).second) {
      fail(path, at, "\"" + c.variants[i] + "\" is listed twice (a duplicate (variant, seed) run)");
    }
  }

  if (!j.contains("seeds")) fail(path, "seeds", "required");
  const json& seeds = j["seeds"];
  if (!seeds.is_array()) fail(path, "seeds", "must be a list of non-negative integers, got " + excerpt(seeds));
  if (seeds.empty()) fail(path, "seeds", "the list is empty");
  std::set<std::uint64_t> seen_seeds;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const std::string at = "seeds[" + std::to_string(i) + "]";
    if (!seeds[i].is_number_unsigned() || seeds[i].get<std::uint64_t>() > (std::uint64_t(1) << 62)) {
      fail(path, at, "must be an integer in [0, 2^62], got " + excerpt(seeds[i]));
    }
    const auto s = seeds[i].get<std::uint64_t>();
    if (!seen_seeds.insert(s).second) fail(path, at, std::to_string(s) + " is listed twice (a duplicate (variant, seed) run)");
    c.seeds.push_back(s);
  }

  auto integer = [&](const char* key, int& out, int lo, int hi) {
    if (!j.contains(key)) return;
    if (!j[key].is_number_integer() || j[key].get<long long>() < lo || j[key].get<long long>() > hi) {
      fail(path, key, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                          excerpt(j[key]));
    }
    out = j[key].get<int>();
  };
  integer("episodes", c.episodes, 0, 1000000);
  integer("threads", c.threads, 1, 256);

  if (!std::filesystem::is_regular_file(c.recipe)) fail(path, "recipe", "no such file: " + c.recipe);
  try {
    load_train_recipe(c.recipe);
  } catch (const std::exception& e) {
    fail(path, "recipe", e.what());
  }
  c.suite = strings(j, "suite", path);
  std::vector<std::string> names;
  for (std::size_t i = 0; i < c.suite.size(); ++i) {
    const std::string at = "suite[" + std::to_string(i) + "]";
    std::string name;
    try {
      name = harness::load_scenario(c.suite[i]).name;
    } catch (const std::exception& e) {
      fail(path, at, e.what());
    }
    // one report needs scenarios of distinct names (gear eval refuses it later)
    const auto same = std::find(names.begin(), names.end(), name);
    if (same != names.end())
      fail(path, at, c.suite[i] + " has the scenario name \"" + name + "\" of suite[" +
                         std::to_string(same - names.begin()) + "] (a report needs distinct scenarios)");
    names.push_back(name);
  }
  check_dirs(c, path);
  return c;
}

}  // namespace gear::policies
