// Tests metrics/task_metrics.cpp: SCD and means on a hand-computed example, the ID/OOD
// split, exit counts, and loud failure on bad input.
#include "metrics/task_metrics.h"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

namespace gear::metrics {
namespace {

using harness::EpisodeResult;
using harness::Task;

EpisodeResult episode(int index, bool success, double error, bool id, ExitStatus exit,
                      Task task = Task::flip) {
  EpisodeResult e;
  e.index = index;
  e.cmd = {task, 5.0};
  e.success = success;
  e.error = error;
  e.in_distribution = id;
  e.exit = exit;
  e.ret = 10.0 * (index + 1);
  e.steps = 100 + index;
  return e;
}

// five flip episodes: three in the training range, two outside
std::vector<EpisodeResult> example() {
  return {episode(0, true, 1.0, true, ExitStatus::success),
          episode(1, false, 2.0, true, ExitStatus::timeout),
          episode(2, true, 0.5, true, ExitStatus::success),
          episode(3, false, 4.0, false, ExitStatus::crash_low),
          episode(4, false, 3.0, false, ExitStatus::timeout)};
}

TEST(TaskMetrics, HandComputedAll) {
  const SplitMetrics m = compute_split(Task::flip, example(), Split::all);
  EXPECT_EQ(m.episodes, 5);
  EXPECT_EQ(m.successes, 2);
  EXPECT_DOUBLE_EQ(m.success_rate, 0.4);
  // SCD = (1/5)(0·1 + 1·2 + 0·0.5 + 1·4 + 1·3) = 9/5
  EXPECT_DOUBLE_EQ(m.scd, 1.8);
  EXPECT_DOUBLE_EQ(m.error_mean, 10.5 / 5);
  EXPECT_DOUBLE_EQ(m.return_mean, 30.0);
  EXPECT_DOUBLE_EQ(m.steps_mean, 102.0);
  const Interval ci = wilson_interval(2, 5);
  EXPECT_DOUBLE_EQ(m.success_ci.lo, ci.lo);
  EXPECT_DOUBLE_EQ(m.success_ci.hi, ci.hi);
  EXPECT_EQ(m.exit_counts[int(ExitStatus::success)], 2);
  EXPECT_EQ(m.exit_counts[int(ExitStatus::timeout)], 2);
  EXPECT_EQ(m.exit_counts[int(ExitStatus::crash_low)], 1);
  EXPECT_EQ(m.exit_counts[int(ExitStatus::nan)], 0);
}

TEST(TaskMetrics, SplitsIdAndOod) {
  const auto rows = compute_task_metrics(Task::flip, example());
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].split, Split::id);
  EXPECT_EQ(rows[1].split, Split::ood);
  EXPECT_EQ(rows[2].split, Split::all);
  // id: episodes 0-2, one failure with error 2
  EXPECT_EQ(rows[0].episodes, 3);
  EXPECT_EQ(rows[0].successes, 2);
  EXPECT_DOUBLE_EQ(rows[0].scd, 2.0 / 3);
  EXPECT_DOUBLE_EQ(rows[0].error_mean, 3.5 / 3);
  // ood: episodes 3-4, both failed
  EXPECT_EQ(rows[1].episodes, 2);
  EXPECT_EQ(rows[1].successes, 0);
  EXPECT_DOUBLE_EQ(rows[1].scd, 3.5);
  EXPECT_DOUBLE_EQ(rows[1].error_mean, 3.5);
  EXPECT_EQ(rows[1].exit_counts[int(ExitStatus::crash_low)], 1);
  // the two splits partition "all"
  EXPECT_EQ(rows[0].episodes + rows[1].episodes, rows[2].episodes);
  EXPECT_NEAR((3 * rows[0].scd + 2 * rows[1].scd) / 5, rows[2].scd, 1e-12);
}

TEST(TaskMetrics, EmptySplitIsLeftOut) {
  std::vector<EpisodeResult> hover;
  for (int i = 0; i < 4; ++i)
    hover.push_back(episode(i, i != 2, 0.05 * i, true, i != 2 ? ExitStatus::success
                                                              : ExitStatus::timeout,
                            Task::hover));
  const auto rows = compute_task_metrics(Task::hover, hover);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].split, Split::id);
  EXPECT_EQ(rows[1].split, Split::all);
  EXPECT_DOUBLE_EQ(rows[1].scd, 0.1 / 4);
  EXPECT_THROW(compute_split(Task::hover, hover, Split::ood), std::invalid_argument);
}

TEST(TaskMetrics, FailsLoudlyOnBadInput) {
  auto eps = example();
  eps[3].error = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(compute_task_metrics(Task::flip, eps), std::invalid_argument);
  EXPECT_THROW(compute_task_metrics(Task::roll, example()), std::invalid_argument);
  EXPECT_THROW(compute_task_metrics(Task::flip, {}), std::invalid_argument);
}

TEST(TaskMetrics, ErrorNamesMatchThePaperColumns) {
  EXPECT_EQ(primary_error_name(Task::hover), "hover_err_m");
  EXPECT_EQ(primary_error_name(Task::flip), "ang_err_rad_s");
  EXPECT_EQ(primary_error_name(Task::roll), "roll_err_rad");
  EXPECT_EQ(primary_error_name(Task::rotate), "vel_err_m_s");
}

}  // namespace
}  // namespace gear::metrics
