// gear average: the uniform weight average of K agent files of one variant, e.g. the last
// snapshots of one training run (policies/average.h, docs/training.md candidate 4).
// Writes the agent to --out and a provenance record beside it (--out + ".json": the
// inputs with their sha256, the build's git revision). Both are written under temporary
// names and renamed, so a failure leaves --out as it was.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/text_file.h"
#include "harness/json_limits.h"
#include "harness/sha256.h"
#include "policies/agent.h"
#include "policies/average.h"

namespace gear::cli {
namespace {

namespace fs = std::filesystem;

// what every record gear average writes says in its "what" key (and how an OUT.json it may
// replace is recognised)
constexpr const char* kRecordWhat = "uniform weight average (gear average)";

void run_average(const std::vector<std::string>& paths, const std::string& out) {
  if (paths.size() < 2) throw std::runtime_error("--policy: give at least two agent files to average");
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& p : paths) {
    if (!fs::is_regular_file(p)) throw std::runtime_error("--policy " + p + ": no such policy file");
    if (fs::exists(out) && fs::equivalent(p, out))
      throw std::runtime_error("--out " + out + ": is one of the --policy files");
    inputs.push_back({{"path", p}, {"sha256", harness::sha256_file(p)}});
  }
  if (fs::is_directory(out)) throw std::runtime_error("--out " + out + ": is a directory (give a file name)");
  // the result replaces --out by rename: only an agent file may be replaced, never a link,
  // a device or anyone's other file
  const fs::file_status st = fs::symlink_status(out);
  if (fs::exists(st)) {
    if (fs::is_symlink(st)) throw std::runtime_error("--out " + out + ": is a symbolic link (give the file itself)");
    if (!fs::is_regular_file(st)) throw std::runtime_error("--out " + out + ": exists and is not a regular file");
    try {
      policies::load_agent(out);
    } catch (const std::exception& e) {
      throw std::runtime_error("--out " + out + ": exists and is not an agent file, refusing to replace it (" +
                               e.what() + ")");
    }
  }
  const fs::path parent = fs::path(out).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw std::runtime_error("--out " + out + ": " + parent.string() +
                             (fs::exists(parent) ? " is a file, not a folder" : ": no such folder"));
  {
    const std::string rec = out + ".json";
    const fs::file_status rs = fs::symlink_status(rec);
    if (fs::exists(rs) && (fs::is_symlink(rs) || !fs::is_regular_file(rs)))
      throw std::runtime_error("--out " + out + ": " + rec + " (its record) exists and is not a regular file");
    if (fs::exists(rs)) {
      if (!harness::json_text_says(read_text(rec), "what", kRecordWhat))
        throw std::runtime_error("--out " + out + ": " + rec +
                                 " exists and is not a gear average record, refusing to replace it");
    }
  }
  const auto agent = policies::average_agents(paths);
  const std::string record_path = out + ".json", record_tmp = record_path + ".tmp";
  write_text(record_tmp, nlohmann::json{{"what", kRecordWhat},
                                        {"variant", agent->variant()},
                                        {"inputs", inputs},
                                        {"git_rev", git_rev()}}
                             .dump(2) + "\n");
  const std::string agent_tmp = out + ".new";
  try {
    agent->save(agent_tmp);
  } catch (...) {
    std::remove(record_tmp.c_str());
    throw;
  }
  // both files are complete before either replaces what --out held
  fs::rename(agent_tmp, out);
  fs::rename(record_tmp, record_path);
  std::cout << "average: " << paths.size() << " " << agent->variant() << " agents -> " << out << " (record "
            << record_path << ", policy sha256 " << harness::sha256_file(out) << ")\n";
}

}  // namespace

void add_average(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "average", "uniform weight average of agent files of one variant (e.g. a run's last snapshots)");
  auto paths = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("--policy", *paths, "agent files to average (at least two, one variant and config)")
      ->required();
  cmd->add_option("--out", *out, "agent file to write (and a provenance record at OUT.json)")->required()->check(kNonEmpty);
  cmd->callback([paths, out] { run_average(*paths, *out); });
}

}  // namespace gear::cli
