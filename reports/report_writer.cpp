// All-or-nothing report output: stage beside DIR, then swap by rename.
#include "reports/report_writer.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "reports/eval_plots.h"
#include "reports/paper_table.h"
#include "reports/results_csv.h"
#include "reports/results_json.h"
#include "reports/summary_md.h"

namespace gear::reports {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path.string() + ": cannot create file");
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

// removes a staging directory unless released
struct StagingDir {
  fs::path path;
  bool keep = false;
  ~StagingDir() {
    std::error_code ec;
    if (!keep && !path.empty()) fs::remove_all(path, ec);
  }
};

// a name beside `dir` that no one else uses
fs::path sibling(const fs::path& dir, const std::string& tag) {
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  std::string name(1, '.');  // hidden; appended piecewise (GCC 12 -Wrestrict false positive)
  name.append(dir.filename().string()).append(1, '.').append(tag).append(1, '-');
  name.append(std::to_string(::getpid())).append(1, '-').append(std::to_string(stamp));
  return dir.parent_path() / name;
}

fs::path normalised(const std::string& dir) {
  fs::path p = fs::absolute(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "out/" -> "out"
  return p;
}

}  // namespace

void check_out_dir(const std::string& dir) {
  if (dir.empty()) throw std::runtime_error("--out: no output directory given");
  const fs::path p = normalised(dir);
  std::error_code ec;
  // replacing the working directory (or a folder above it) would pull the caller's files away
  const fs::path cwd = fs::weakly_canonical(fs::current_path(ec), ec), target = fs::weakly_canonical(p, ec);
  if (!target.empty() && !cwd.empty()) {
    const auto [t_end, c_it] = std::mismatch(target.begin(), target.end(), cwd.begin(), cwd.end());
    if (t_end == target.end())
      throw std::runtime_error(dir + ": --out is the working directory or a folder above it (give a report folder)");
  }
  // a parent that is a file, or a path that cannot be created, fails now, not after the run
  for (fs::path up = p.parent_path(); !up.empty(); up = up.parent_path()) {
    if (fs::exists(up, ec)) {
      if (!fs::is_directory(up, ec)) throw std::runtime_error(dir + ": --out: " + up.string() + " is not a directory");
      break;
    }
    if (up == up.parent_path()) break;
  }
  if (!fs::exists(p, ec)) return;
  if (!fs::is_directory(p, ec))
    throw std::runtime_error(dir + ": --out exists and is not a directory");
  if (fs::is_empty(p, ec)) return;
  if (!fs::exists(p / "results.json", ec))
    throw std::runtime_error(dir + ": --out is a non-empty directory without results.json "
                             "(not an earlier evaluation; refusing to replace it)");
}

std::vector<std::string> write_eval_report(const EvalReport& report, const std::string& dir,
                                           const WriteOptions& options) {
  check_out_dir(dir);
  const fs::path out = normalised(dir);
  fs::create_directories(out.parent_path());

  // everything is produced before DIR is touched
  StagingDir stage{sibling(out, "staging")};
  fs::create_directory(stage.path);
  std::vector<std::string> files;

  const auto paper_path = find_paper_table(options.paper_table);
  std::optional<PaperTable> paper;
  if (paper_path) paper = load_paper_table(*paper_path);

  nlohmann::json j = results_json(report);
  j["paper_table"] = paper ? nlohmann::json(paper->path) : nlohmann::json(nullptr);
  write_text(stage.path / "results.json", j.dump(2) + "\n");
  files.push_back("results.json");
  write_text(stage.path / "results.csv", results_csv(report));
  files.push_back("results.csv");
  write_text(stage.path / "summary.md", summary_markdown(report, paper ? &*paper : nullptr));
  files.push_back("summary.md");
  for (const auto& [name, text] : options.extra_files) {
    const fs::path rel = fs::path(name).lexically_normal();
    if (rel.empty() || rel.is_absolute() || *rel.begin() == "..")
      throw std::invalid_argument("write_eval_report: extra file '" + name + "' leaves DIR");
    fs::create_directories((stage.path / rel).parent_path());
    write_text(stage.path / rel, text);
    files.push_back(rel.string());
  }
  if (options.plots) {
    fs::create_directory(stage.path / "plots");
    for (const auto& f : write_eval_plots(report, (stage.path / "plots").string()))
      files.push_back("plots/" + f);
  }

  // swap: old DIR aside, stage in, old removed; roll back if the second rename fails
  std::error_code ec;
  fs::path old;
  if (fs::exists(out, ec)) {
    old = sibling(out, "old");
    fs::rename(out, old);
  }
  fs::rename(stage.path, out, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, out);
    throw std::runtime_error(dir + ": cannot move the results into place: " + ec.message());
  }
  stage.keep = true;
  if (!old.empty()) fs::remove_all(old, ec);
  return files;
}

}  // namespace gear::reports
