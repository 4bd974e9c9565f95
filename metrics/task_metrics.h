// Per-task evaluation metrics (SPEC §8) over the episodes of one scenario, split into
// in-distribution (command inside the training range), out-of-distribution, and all:
// success rate with its 95 % Wilson interval, SCD, mean primary error, exit counts.
#pragma once
#include <array>
#include <string_view>
#include <vector>

#include "harness/command.h"
#include "harness/episode.h"
#include "metrics/wilson.h"
#include "physics/exit_status.h"

namespace gear::metrics {

enum class Split { id, ood, all };
inline constexpr std::array<Split, 3> kAllSplits{Split::id, Split::ood, Split::all};

constexpr std::string_view to_string(Split s) {
  switch (s) {
    case Split::id: return "id";
    case Split::ood: return "ood";
    case Split::all: return "all";
  }
  return "?";
}

// name of each task's primary error with its unit, as the paper's Table I columns
// (paper/table1.json): Hover.Err, Ang.Err, Roll.Err, Vel.Err
constexpr std::string_view primary_error_name(harness::Task t) {
  switch (t) {
    case harness::Task::hover: return "hover_err_m";
    case harness::Task::flip: return "ang_err_rad_s";
    case harness::Task::roll: return "roll_err_rad";
    case harness::Task::rotate: return "vel_err_m_s";
  }
  return "?";
}

struct SplitMetrics {
  harness::Task task = harness::Task::hover;
  Split split = Split::all;
  int episodes = 0;
  int successes = 0;
  double success_rate = 0;  // fraction in [0, 1]
  Interval success_ci;      // 95 % Wilson
  // success-conditioned deviation: (1/N) Σ (1 − 1{success_i}) C_i, C_i = primary error;
  // the error mass of the failures, averaged over all N episodes
  double scd = 0;
  double error_mean = 0;  // mean primary error over all N episodes
  double return_mean = 0;  // mean undiscounted return
  double steps_mean = 0;   // mean episode length (policy steps)
  std::array<int, kExitStatusCount> exit_counts{};  // indexed by ExitStatus
};

// metrics of the episodes in one split. Throws std::invalid_argument when the split is
// empty, when an episode belongs to another task, or when an error is not finite.
SplitMetrics compute_split(harness::Task task, const std::vector<harness::EpisodeResult>& episodes,
                           Split split);

// id, ood, all in that order; id and ood only when they hold at least one episode
// (a hover scenario has no out-of-distribution commands), all always
std::vector<SplitMetrics> compute_task_metrics(harness::Task task,
                                               const std::vector<harness::EpisodeResult>& episodes);

}  // namespace gear::metrics
