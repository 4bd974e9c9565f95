// Per-task, per-split evaluation metrics (SPEC §8).
#include "metrics/task_metrics.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gear::metrics {
namespace {

bool in_split(const harness::EpisodeResult& e, Split s) {
  switch (s) {
    case Split::id: return e.in_distribution;
    case Split::ood: return !e.in_distribution;
    case Split::all: return true;
  }
  return false;
}

}  // namespace

SplitMetrics compute_split(harness::Task task, const std::vector<harness::EpisodeResult>& episodes,
                           Split split) {
  SplitMetrics m;
  m.task = task;
  m.split = split;
  double failed_error_sum = 0, error_sum = 0, return_sum = 0, steps_sum = 0;
  for (const auto& e : episodes) {
    if (e.cmd.task != task)
      throw std::invalid_argument("metrics: episode " + std::to_string(e.index) + " is a " +
                                  std::string(harness::to_string(e.cmd.task)) +
                                  " episode, expected " + std::string(harness::to_string(task)));
    if (!in_split(e, split)) continue;
    // a non-finite error would silently poison SCD and the mean: fail loudly instead
    if (!std::isfinite(e.error))
      throw std::invalid_argument("metrics: " + std::string(harness::to_string(task)) +
                                  " episode " + std::to_string(e.index) +
                                  " has a non-finite primary error");
    const int exit_index = static_cast<int>(e.exit);
    if (exit_index < 0 || exit_index >= kExitStatusCount)
      throw std::invalid_argument("metrics: episode " + std::to_string(e.index) +
                                  " has an invalid exit status");
    ++m.episodes;
    if (e.success) ++m.successes;
    else failed_error_sum += e.error;
    error_sum += e.error;
    return_sum += e.ret;
    steps_sum += e.steps;
    ++m.exit_counts[exit_index];
  }
  if (m.episodes == 0)
    throw std::invalid_argument("metrics: no " + std::string(harness::to_string(task)) +
                                " episodes in split '" + std::string(to_string(split)) + "'");
  const double n = m.episodes;
  m.success_rate = m.successes / n;
  m.success_ci = wilson_interval(m.successes, m.episodes);
  m.scd = failed_error_sum / n;
  m.error_mean = error_sum / n;
  m.return_mean = return_sum / n;
  m.steps_mean = steps_sum / n;
  return m;
}

std::vector<SplitMetrics> compute_task_metrics(harness::Task task,
                                               const std::vector<harness::EpisodeResult>& episodes) {
  int n_id = 0;
  for (const auto& e : episodes) n_id += e.in_distribution ? 1 : 0;
  const int n_ood = static_cast<int>(episodes.size()) - n_id;
  std::vector<SplitMetrics> out;
  if (n_id > 0) out.push_back(compute_split(task, episodes, Split::id));
  if (n_ood > 0) out.push_back(compute_split(task, episodes, Split::ood));
  out.push_back(compute_split(task, episodes, Split::all));
  return out;
}

}  // namespace gear::metrics
