// summary.md writer.
#include "reports/summary_md.h"

#include <cstdio>
#include <sstream>
#include <vector>

#include "harness/task.h"

namespace gear::reports {
namespace {

// where our primary errors are not the paper's quantity, so that the columns are not read
// side by side as equals (harness/task.h has the definitions)
constexpr const char* kErrorDefinitions =
    "**Errors are ours, not always the paper's quantity.** Hover.Err: final distance to the "
    "target (m). Ang.Err: the mean body-rate error over the loop's steps (all steps if the "
    "loop never completes), rad/s. Roll.Err: final roll-angle error (rad). Vel.Err: the mean "
    "speed error over every step (m/s). The paper does not define over which "
    "steps its errors are taken; compare our error columns across our rows, and the success "
    "rates (same criteria) with the paper's.\n";

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

const char* task_head(harness::Task t) {
  switch (t) {
    case harness::Task::hover: return "Hover";
    case harness::Task::flip: return "Flip";
    case harness::Task::roll: return "Roll";
    case harness::Task::rotate: return "Rotate";
  }
  return "?";
}

// the "all" row of the first scenario of this task, if the policy ran one
const metrics::SplitMetrics* all_row(const PolicyRecord& p, harness::Task t) {
  for (const auto& run : p.runs)
    for (const auto& m : run.metrics)
      if (m.task == t && m.split == metrics::Split::all) return &m;
  return nullptr;
}

void our_row(std::ostringstream& out, const PolicyRecord& p) {
  out << "| " << p.label << " | **ours** |";
  for (harness::Task t : harness::kAllTasks) {
    if (const auto* m = all_row(p, t))
      out << ' ' << fmt("%.2f", 100 * m->success_rate) << " | " << fmt("%.4f", m->scd) << " | "
          << fmt("%.4f", m->error_mean) << " |";
    else
      out << " — | — | — |";
  }
  out << "\n";
}

void paper_row(std::ostringstream& out, const PaperRow& r) {
  out << "| " << r.variant << " | paper |";
  for (harness::Task t : harness::kAllTasks) {
    const PaperCell& c = r.task[static_cast<int>(t)];
    if (c.present)
      out << ' ' << fmt("%.2f", c.success_pct) << " | " << fmt("%.4f", c.scd) << " | "
          << fmt("%.4f", c.error) << " |";
    else
      out << " — | — | — |";
  }
  out << "\n";
}

std::string exits_text(const metrics::SplitMetrics& m) {
  std::string s;
  for (int i = 0; i < kExitStatusCount; ++i)
    if (m.exit_counts[i] > 0)
      s += (s.empty() ? "" : ", ") + std::string(to_string(static_cast<ExitStatus>(i))) + " " +
           std::to_string(m.exit_counts[i]);
  return s;
}

}  // namespace

std::string summary_markdown(const EvalReport& r, const PaperTable* paper) {
  std::ostringstream out;
  out << "# Evaluation summary\n\n";
  out << "Policies:";
  for (const auto& p : r.policies)
    out << " `" << p.policy << "` (" << p.label
        << (p.policy_sha256.empty() ? "" : ", sha256 " + p.policy_sha256.substr(0, 12)) << ");";
  out << "\n\nScenarios:";
  for (const auto& s : r.scenarios)
    out << " `" << s.path << "` (" << harness::to_string(s.task) << ", " << s.episodes
        << " episodes, seed " << s.seed << ", training range [" << fmt("%g", s.train.lo) << ", "
        << fmt("%g", s.train.hi) << "]);";
  out << "\n\n";

  out << "## Table I layout\n\n";
  out << "All episodes of each scenario (in- and out-of-distribution commands together, as "
         "the paper's 4096 test episodes per task). SR: success rate (%); SCD: "
         "success-conditioned deviation (1/N) Σ (1 − 1{success}) · error; the last column of "
         "each task is its primary error. **ours**: this run; paper: the paper's Table I";
  if (paper)
    out << " (`" << paper->path << "`" << (paper->source.empty() ? "" : ": " + paper->source)
        << ")";
  else
    out << " (not found: pass --paper-table FILE to show it)";
  out << ".";
  // one column set per task: where the report holds several scenarios of a task, say which
  for (harness::Task t : harness::kAllTasks) {
    std::vector<const ScenarioRecord*> of_task;
    for (const auto& s : r.scenarios)
      if (s.task == t) of_task.push_back(&s);
    if (of_task.size() > 1)
      out << " " << task_head(t) << " columns: the first of its " << of_task.size() << " scenarios, `"
          << of_task.front()->path << "` (every scenario's rows are in the sections below).";
  }
  out << "\n\n| Method | Source |";
  for (harness::Task t : harness::kAllTasks)
    out << ' ' << task_head(t) << " SR (%) ↑ | " << task_head(t) << " SCD ↓ | " << harness::error_name(t)
        << " ↓ |";
  out << "\n|---|---|";
  for (int i = 0; i < harness::kTaskCount; ++i) out << "---:|---:|---:|";
  out << "\n";
  // paper order, each of our variants just above its paper row; the rest at the end
  std::vector<bool> placed(r.policies.size(), false);
  if (paper)
    for (const auto& row : paper->rows) {
      for (std::size_t i = 0; i < r.policies.size(); ++i)
        if (r.policies[i].variant == row.variant) {
          our_row(out, r.policies[i]);
          placed[i] = true;
        }
      paper_row(out, row);
    }
  for (std::size_t i = 0; i < r.policies.size(); ++i)
    if (!placed[i]) our_row(out, r.policies[i]);
  out << "\n" << kErrorDefinitions;

  out << "\n## Per split\n\n";
  out << "ID: command inside the scenario's training range; OOD: outside it. 95 % Wilson "
         "interval on the success rate.\n\n";
  out << "| Method | Scenario | Task | Split | Episodes | SR (%) [95 % CI] | SCD | Error | "
         "Exits |\n|---|---|---|---|---:|---|---:|---:|---|\n";
  for (const auto& p : r.policies)
    for (const auto& run : p.runs)
      for (const auto& m : run.metrics)
        out << "| " << p.label << " | " << r.scenarios.at(run.scenario).name << " | "
            << harness::to_string(m.task) << " | " << metrics::to_string(m.split) << " | "
            << m.episodes << " | " << fmt("%.2f", 100 * m.success_rate) << " ["
            << fmt("%.2f", 100 * m.success_ci.lo) << ", " << fmt("%.2f", 100 * m.success_ci.hi)
            << "] | " << fmt("%.4f", m.scd) << " | " << fmt("%.4f", m.error_mean) << ' '
            << metrics::primary_error_name(m.task) << " | " << exits_text(m) << " |\n";

  out << "\n## Run\n\n";
  out << "- git " << r.build.git_rev << ", " << r.build.compiler << ", " << r.build.build_type
      << ", " << r.build.simd << "; " << r.build.cpu << ", " << r.build.libc << "\n";
  out << "- " << r.threads << " threads" << (r.ranks > 1 ? " on each of " + std::to_string(r.ranks) + " MPI ranks" : "") << "; " << r.env_steps << " env steps in "
      << fmt("%.2f", r.wall_s) << " s = "
      << fmt("%.0f", r.wall_s > 0 ? r.env_steps / r.wall_s : 0.0) << " env-steps/s\n";
  if (r.seed) out << "- seed override " << *r.seed << "\n";
  if (r.episodes) out << "- episode override " << *r.episodes << "\n";
  out << "- started " << r.started_utc << "\n";
  if (!r.command_line.empty()) out << "- `" << r.command_line << "`\n";
  return out.str();
}

}  // namespace gear::reports
