// gear quality: time-to-quality curves of training runs. Evaluates every policy snapshot a
// run saved (`gear train --snapshots K`: DIR/snapshots/snap<k>.policy + .json with its
// steps and wall seconds) on the given scenarios and writes, into --out (all or nothing),
// time_to_quality.csv (run, k, steps, wall_s, success rate per scenario and their mean)
// and time_to_quality.png (mean success rate against training wall seconds, one line per
// run). --from-csv adds the rows of earlier time_to_quality.csv files to both, without
// evaluating them again (runs measured in other sessions, whose folders are gone). Used to
// compare training recipes by cost (docs/training.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/eval_run.h"
#include "cli/text_file.h"
#include "policies/agent.h"
#include "reports/staged_dir.h"
#include "reports/quality_plot.h"

namespace gear::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct QualityArgs {
  std::vector<std::string> runs, labels, scenarios, from_csv;
  int episodes = 256, threads = 0;
  std::string out;
};

const std::vector<std::string> kLeadColumns = {"run", "label", "k", "steps", "wall_s"};

// the rows of earlier time_to_quality.csv files (one header for all of them), each cell
// checked; adds one curve per (run, label) in the order the rows name them
struct EarlierRows {
  std::vector<std::string> header;
  std::string rows;  // as read, each line ending in '\n'
  std::vector<reports::QualityCurve> curves;
};

// a whole cell that is a finite number in [lo, hi]; else throws naming where it is
double number_in(const std::string& cell, double lo, double hi, const std::string& where) {
  double v = 0;
  std::size_t used = 0;
  try {
    v = std::stod(cell, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != cell.size() || !std::isfinite(v) || v < lo || v > hi) {
    char range[64];
    std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
    throw std::runtime_error(where + ": '" + cell + "' is not a number in " + range);
  }
  return v;
}

EarlierRows read_earlier(const std::vector<std::string>& files) {
  EarlierRows e;
  std::vector<std::string> keys;  // run + ',' + label of each curve added
  for (const std::string& file : files) {
    require_file("--from-csv", file);
    std::istringstream in(read_text(file));
    std::string line;
    std::getline(in, line);
    const std::vector<std::string> head = split_csv_line(line);
    const bool shaped = head.size() >= kLeadColumns.size() + 2 && head.back() == "mean_success" &&
                        std::equal(kLeadColumns.begin(), kLeadColumns.end(), head.begin());
    if (!shaped)
      throw std::runtime_error(file + ": line 1: not a time_to_quality.csv header (run,label,k,steps,wall_s,"
                               "<scenario>_success...,mean_success)");
    if (e.header.empty()) e.header = head;
    if (head != e.header)
      throw std::runtime_error(file + ": line 1: other columns than " + files[0] + "'s (" + line + ")");
    for (int n = 2; std::getline(in, line); ++n) {
      if (line.empty()) continue;
      const std::vector<std::string> c = split_csv_line(line);
      const std::string at = file + ": line " + std::to_string(n);
      if (c.size() != head.size())
        throw std::runtime_error(at + ": " + std::to_string(c.size()) + " cells, the header has " +
                                 std::to_string(head.size()));
      const auto number = [&](std::size_t i, double lo, double hi) {
        return number_in(c[i], lo, hi, at + ": column '" + head[i] + "'");
      };
      number(2, 1, 1e9);   // k
      number(3, 0, 1e15);  // steps
      const double wall = number(4, 0, 1e9);
      for (std::size_t i = kLeadColumns.size(); i + 1 < head.size(); ++i) number(i, 0, 1);
      const double mean = number(head.size() - 1, 0, 1);
      const std::string key = c[0] + "," + c[1];
      const auto it = std::find(keys.begin(), keys.end(), key);
      const std::size_t at_curve = static_cast<std::size_t>(it - keys.begin());
      if (it == keys.end()) {
        keys.push_back(key);
        e.curves.push_back({c[1], {}, {}});
      }
      reports::QualityCurve& curve = e.curves[at_curve];
      curve.wall_s.push_back(wall);
      curve.mean_success.push_back(mean);
      e.rows += line + "\n";
    }
  }
  return e;
}

void run_quality(const QualityArgs& a) {
  if (a.runs.empty() && a.from_csv.empty()) throw std::runtime_error("give --run (with --scenario) or --from-csv");
  if (!a.runs.empty() && a.scenarios.empty()) throw std::runtime_error("--run needs --scenario");
  if (a.runs.empty() && !a.scenarios.empty())
    throw std::runtime_error("--scenario evaluates --run snapshots: without --run it would be ignored");
  for (const auto* list : {&a.runs, &a.from_csv})  // one run (or table) twice would count twice
    for (std::size_t i = 0; i < list->size(); ++i)
      for (std::size_t k = 0; k < i; ++k)
        if (fs::weakly_canonical((*list)[i]) == fs::weakly_canonical((*list)[k]))
          throw std::runtime_error((list == &a.runs ? "--run " : "--from-csv ") + (*list)[i] + ": given twice");
  if (!a.labels.empty() && a.labels.size() != a.runs.size())
    throw std::runtime_error("--label: give one per --run (" + std::to_string(a.runs.size()) + ")");
  for (const auto* list : {&a.runs, &a.labels})  // cells of the CSV this writes
    for (const std::string& x : *list)
      if (x.find_first_of(",\n") != std::string::npos)
        throw std::runtime_error((list == &a.runs ? "--run '" : "--label '") + x + "': no commas or newlines (a CSV cell)");
  if (fs::exists(a.out) && !fs::is_directory(a.out)) throw std::runtime_error("--out " + a.out + ": is a file");
  if (fs::is_directory(a.out) && !fs::is_empty(a.out) && !fs::exists(fs::path(a.out) / "time_to_quality.csv"))
    throw std::runtime_error("--out " + a.out + ": a non-empty directory that is not a time-to-quality report");
  {
    std::vector<std::string> inputs = a.scenarios;
    inputs.insert(inputs.end(), a.from_csv.begin(), a.from_csv.end());
    for (const std::string& r : a.runs) inputs.push_back((fs::path(r) / "snapshots").string());
    reports::check_inputs_outside(a.out, inputs);
  }
  const EarlierRows early = read_earlier(a.from_csv);
  // every snapshot of every run, checked before the first episode
  struct Snap {
    int run = 0, k = 0;
    long long steps = 0;
    double wall_s = 0;
    std::string policy, record;
  };
  std::vector<Snap> snaps;
  for (std::size_t r = 0; r < a.runs.size(); ++r) {
    const fs::path dir = fs::path(a.runs[r]) / "snapshots";
    if (!fs::is_directory(dir)) throw std::runtime_error(dir.string() + ": no snapshots (gear train --snapshots K)");
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".policy" && !fs::exists(fs::path(e.path()).replace_extension(".json")))
        throw std::runtime_error(e.path().string() + ": its record " +
                                 fs::path(e.path()).replace_extension(".json").filename().string() +
                                 " (steps, wall seconds) is missing");
      if (e.path().extension() != ".json") continue;
      std::ifstream in(e.path());
      json j;
      try {
        j = json::parse(in);
        // each field by name, so that a wrong type or value says which
        const auto field = [&](const char* key) -> const json& {
          if (!j.contains(key)) throw std::runtime_error(std::string("field '") + key + "' missing");
          const json& v = j[key];
          if (!v.is_number()) throw std::runtime_error(std::string("field '") + key + "' must be a number");
          if (v.get<double>() < 0 || !std::isfinite(v.get<double>()))
            throw std::runtime_error(std::string("field '") + key + "' must be a finite number >= 0");
          return v;
        };
        if (!field("k").is_number_integer()) throw std::runtime_error("field 'k' must be an integer");
        Snap s{static_cast<int>(r), field("k").get<int>(), field("steps").get<long long>(), field("wall_s").get<double>(),
               (dir / (e.path().stem().string() + ".policy")).string(), ""};
        if (!fs::is_regular_file(s.policy)) throw std::runtime_error("missing " + s.policy);
        s.record = e.path().string();
        snaps.push_back(s);
      } catch (const std::exception& ex) {
        throw std::runtime_error(e.path().string() + ": " + ex.what());
      }
    }
  }
  // in k order (the record's name breaks ties, so the message names the same file every time)
  std::sort(snaps.begin(), snaps.end(), [](const Snap& x, const Snap& y) {
    return x.run != y.run ? x.run < y.run : x.k != y.k ? x.k < y.k : x.record < y.record;
  });
  for (std::size_t i = 1; i < snaps.size(); ++i)
    if (snaps[i].run == snaps[i - 1].run && snaps[i].k == snaps[i - 1].k)
      throw std::runtime_error(snaps[i].record + ": field 'k': snapshot " + std::to_string(snaps[i].k) +
                               " is listed twice (also " + snaps[i - 1].record + ")");
  // every snapshot loads, and a run's snapshots are of one variant
  std::vector<std::string> run_variant(a.runs.size());
  for (const Snap& s : snaps) {
    std::string v;
    try {
      v = policies::load_agent(s.policy)->variant();
    } catch (const std::exception& ex) {
      throw std::runtime_error(std::string("--run ") + a.runs[s.run] + ": " + ex.what());
    }
    if (run_variant[s.run].empty()) run_variant[s.run] = v;
    if (v != run_variant[s.run])
      throw std::runtime_error("--run " + a.runs[s.run] + ": " + s.policy + " holds variant " + v +
                               ", the run's other snapshots " + run_variant[s.run]);
  }
  if (!a.runs.empty() && snaps.empty()) throw std::runtime_error("--run: no snapshots found");

  std::vector<std::string> header = kLeadColumns;
  for (const auto& s : a.scenarios) header.push_back(fs::path(s).stem().string() + "_success");
  header.push_back("mean_success");
  if (a.runs.empty()) header = early.header;
  if (header != early.header && !early.header.empty())
    throw std::runtime_error("--from-csv " + a.from_csv[0] + ": its scenario columns differ from --scenario's");
  std::ostringstream csv;
  for (std::size_t i = 0; i < header.size(); ++i) csv << (i ? "," : "") << header[i];
  csv << "\n" << early.rows;
  std::vector<reports::QualityCurve> curves(a.runs.size());
  for (std::size_t r = 0; r < a.runs.size(); ++r) curves[r].label = a.labels.empty() ? a.runs[r] : a.labels[r];
  for (const Snap& s : snaps) {
    EvalArgs e;
    e.policies = {s.policy};
    e.scenarios = a.scenarios;
    e.episodes = a.episodes;
    e.threads = a.threads;
    e.record = 0;
    e.plots = false;
    e.command_line = "gear quality (snapshot " + s.policy + ")";
    const reports::EvalReport rep = evaluate(e, "quality");
    csv << a.runs[s.run] << "," << curves[s.run].label << "," << s.k << "," << s.steps << "," << s.wall_s;
    double sum = 0;
    for (const auto& run : rep.policies[0].runs) {
      for (const auto& m : run.metrics) {
        if (m.split != metrics::Split::all) continue;
        csv << "," << m.success_rate;
        sum += m.success_rate;
      }
    }
    const double mean = sum / static_cast<double>(a.scenarios.size());
    csv << "," << mean << "\n";
    curves[s.run].wall_s.push_back(s.wall_s);
    curves[s.run].mean_success.push_back(mean);
    std::printf("quality: %s snapshot %d (%lld steps, %.0f s): mean success %.2f %%\n", curves[s.run].label.c_str(),
                s.k, s.steps, s.wall_s, 100 * mean);
    std::fflush(stdout);
  }
  // all or nothing: a staging directory beside --out, then rename
  fs::path out = fs::path(a.out).lexically_normal();
  if (out.filename().empty()) out = out.parent_path();  // "q/" -> "q"
  const fs::path stage = out.parent_path() / ("." + out.filename().string() + ".tmp");
  fs::remove_all(stage);
  fs::create_directories(stage);
  {
    std::ofstream f(stage / "time_to_quality.csv", std::ios::binary);
    f << csv.str();
    if (!f) throw std::runtime_error("cannot write " + (stage / "time_to_quality.csv").string());
  }
  curves.insert(curves.begin(), early.curves.begin(), early.curves.end());
  reports::write_quality_plot(curves, (stage / "time_to_quality.png").string());
  fs::remove_all(out);
  fs::rename(stage, out);
  std::printf("wrote %s: time_to_quality.csv, time_to_quality.png\n", a.out.c_str());
}

}  // namespace

void add_quality(CLI::App& app) {
  auto a = std::make_shared<QualityArgs>();
  auto* cmd = app.add_subcommand("quality", "time-to-quality curves: evaluate training runs' policy snapshots");
  cmd->add_option("--run", a->runs, "training run directory with snapshots/ (repeat)");
  cmd->add_option("--label", a->labels, "legend label per --run")->check(kLabel);
  cmd->add_option("--scenario", a->scenarios, "scenario files (e.g. scenarios/validation/*.json), with --run");
  cmd->add_option("--from-csv", a->from_csv,
                  "rows of an earlier time_to_quality.csv to plot beside the runs, not evaluated again (repeat)");
  cmd->add_option("--episodes", a->episodes, "episodes per scenario and snapshot")->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "worker threads (default 0 = all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--out", a->out, "output directory (replaced as a whole on success)")->required()->check(kNonEmpty);
  cmd->callback([a] { run_quality(*a); });
}

}  // namespace gear::cli
