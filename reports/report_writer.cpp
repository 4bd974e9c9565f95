// All-or-nothing report output (reports/staged_dir.h) and the check of --out.
#include "reports/report_writer.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "reports/episodes_csv.h"
#include "reports/eval_plots.h"
#include "reports/paper_table.h"
#include "reports/results_csv.h"
#include "reports/results_json.h"
#include "reports/staged_dir.h"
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

}  // namespace

void check_out_dir(const std::string& dir) {
  check_replaceable(dir, "results.json", kResultsFormat, "an earlier evaluation");
}

std::vector<std::string> write_eval_report(const EvalReport& report, const std::string& dir,
                                           const WriteOptions& options) {
  check_out_dir(dir);
  std::vector<std::string> files;
  // everything is produced before DIR is touched
  write_staged(dir, [&](const fs::path& stage_path) {
    const auto paper_path = find_paper_table(options.paper_table);
    std::optional<PaperTable> paper;
    if (paper_path) paper = load_paper_table(*paper_path);

    nlohmann::json j = results_json(report);
    j["paper_table"] = paper ? nlohmann::json(paper->path) : nlohmann::json(nullptr);
    write_text(stage_path / "results.json", j.dump(2) + "\n");
    files.push_back("results.json");
    write_text(stage_path / "results.csv", results_csv(report));
    files.push_back("results.csv");
    write_text(stage_path / "episodes.csv", episodes_csv(report));
    files.push_back("episodes.csv");
    write_text(stage_path / "summary.md", summary_markdown(report, paper ? &*paper : nullptr));
    files.push_back("summary.md");
    for (const auto& [name, text] : options.extra_files) {
      const fs::path rel = fs::path(name).lexically_normal();
      if (rel.empty() || rel.is_absolute() || *rel.begin() == "..")
        throw std::invalid_argument("write_eval_report: extra file '" + name + "' leaves DIR");
      fs::create_directories((stage_path / rel).parent_path());
      write_text(stage_path / rel, text);
      files.push_back(rel.string());
    }
    if (options.plots) {
      fs::create_directory(stage_path / "plots");
      for (const auto& f : write_eval_plots(report, (stage_path / "plots").string()))
        files.push_back("plots/" + f);
    }
  });
  return files;
}

}  // namespace gear::reports
