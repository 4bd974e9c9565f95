// Tests metrics/seed_aggregate.cpp: t quantiles against tables, mean intervals, the IQM
// as scipy.stats.trim_mean(x, 0.25), and the stratified bootstrap.
#include "metrics/seed_aggregate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace gear::metrics {
namespace {

TEST(SeedAggregate, StudentTQuantilesMatchTables) {
  EXPECT_NEAR(student_t_quantile(1), 12.7062, 1e-4);
  EXPECT_NEAR(student_t_quantile(2), 4.3027, 1e-4);
  EXPECT_NEAR(student_t_quantile(4), 2.7764, 1e-4);
  EXPECT_NEAR(student_t_quantile(9), 2.2622, 1e-4);
  EXPECT_NEAR(student_t_quantile(29), 2.0452, 1e-4);
  EXPECT_NEAR(student_t_quantile(10, 0.01), 3.1693, 1e-4);
  // large df tends to the normal quantile
  EXPECT_NEAR(student_t_quantile(100000), kZ95, 1e-4);
  EXPECT_THROW(student_t_quantile(0), std::invalid_argument);
}

TEST(SeedAggregate, MeanIntervalHandComputed) {
  // mean 3, sample sd sqrt(2.5), sem sqrt(0.5), t_4 = 2.77645
  const MeanCI r = mean_ci({1, 2, 3, 4, 5});
  EXPECT_EQ(r.n, 5);
  EXPECT_DOUBLE_EQ(r.mean, 3.0);
  EXPECT_NEAR(r.hi - r.mean, 2.776445 * std::sqrt(0.5), 1e-5);
  EXPECT_NEAR(r.mean - r.lo, r.hi - r.mean, 1e-12);
  const MeanCI one = mean_ci({0.7});
  EXPECT_EQ(one.lo, 0.7);
  EXPECT_EQ(one.hi, 0.7);
  EXPECT_THROW(mean_ci({}), std::invalid_argument);
  EXPECT_THROW(mean_ci({1.0, std::nan("")}), std::invalid_argument);
}

TEST(SeedAggregate, IqmTrimsAQuarterEachSide) {
  EXPECT_DOUBLE_EQ(iqm({1, 2, 3, 4, 5, 6, 7, 8}), 4.5);
  EXPECT_DOUBLE_EQ(iqm({100, 2, 3, 4, 5, 6, 7, 1}), 4.5);  // outlier trimmed
  EXPECT_DOUBLE_EQ(iqm({1, 2, 9}), 4.0);                  // n = 3: floor(0.75) = 0 cut
  EXPECT_DOUBLE_EQ(iqm({1, 2, 3, 4, 50}), 3.0);           // n = 5: one cut each side
}

TEST(SeedAggregate, StratifiedBootstrapKeepsStrata) {
  // task 0 always 0, task 1 always 1: any within-task resample has four of each, so the
  // IQM is exactly 0.5 in every replicate (an unstratified bootstrap would vary)
  Rng rng(7);
  const IqmCI r = iqm_stratified_bootstrap({{0, 0, 0, 0}, {1, 1, 1, 1}}, rng, 500);
  EXPECT_DOUBLE_EQ(r.iqm, 0.5);
  EXPECT_DOUBLE_EQ(r.lo, 0.5);
  EXPECT_DOUBLE_EQ(r.hi, 0.5);
}

TEST(SeedAggregate, BootstrapIntervalBracketsAndRepeats) {
  const std::vector<std::vector<double>> scores{{0.90, 0.95, 0.80, 0.99, 0.85},
                                                {0.60, 0.75, 0.70, 0.40, 0.65}};
  Rng a(42), b(42), c(43);
  const IqmCI ra = iqm_stratified_bootstrap(scores, a, 2000);
  const IqmCI rb = iqm_stratified_bootstrap(scores, b, 2000);
  const IqmCI rc = iqm_stratified_bootstrap(scores, c, 2000);
  EXPECT_EQ(ra.lo, rb.lo);
  EXPECT_EQ(ra.hi, rb.hi);
  EXPECT_LT(ra.lo, ra.iqm);
  EXPECT_GT(ra.hi, ra.iqm);
  EXPECT_GT(ra.lo, 0.4);
  EXPECT_LT(ra.hi, 0.99);
  EXPECT_NEAR(rc.lo, ra.lo, 0.05);  // another stream, about the same interval
  EXPECT_NEAR(rc.hi, ra.hi, 0.05);
  Rng d(1);
  EXPECT_THROW(iqm_stratified_bootstrap({{1, 2}, {3, 4}}, d), std::invalid_argument);
  EXPECT_THROW(iqm_stratified_bootstrap({{1, 2, 3}, {3, 4}}, d), std::invalid_argument);
}

SplitMetrics row(harness::Task t, Split s, double sr) {
  SplitMetrics m;
  m.task = t;
  m.split = s;
  m.success_rate = sr;
  m.scd = 1 - sr;
  m.error_mean = 2 * (1 - sr);
  return m;
}

TEST(SeedAggregate, AcrossSeedsPerTaskAndSplit) {
  using harness::Task;
  std::vector<std::vector<SplitMetrics>> per_seed;
  for (double sr : {0.90, 0.80, 1.00})
    per_seed.push_back({row(Task::hover, Split::all, sr), row(Task::flip, Split::all, sr / 2)});
  const auto agg = aggregate_seeds(per_seed);
  ASSERT_EQ(agg.size(), 2u);
  EXPECT_EQ(agg[1].task, Task::flip);
  EXPECT_NEAR(agg[0].success_rate.mean, 0.9, 1e-12);
  EXPECT_NEAR(agg[1].success_rate.mean, 0.45, 1e-12);
  EXPECT_NEAR(agg[0].scd.mean, 0.1, 1e-12);
  // sd 0.1, sem 0.1/sqrt(3), t_2 = 4.3027
  EXPECT_NEAR(agg[0].success_rate.hi - 0.9, 4.302653 * 0.1 / std::sqrt(3.0), 1e-5);
  Rng rng(3);
  const IqmCI q = success_rate_iqm(per_seed, Split::all, rng, 1000);
  EXPECT_NEAR(q.iqm, iqm({0.9, 0.8, 1.0, 0.45, 0.4, 0.5}), 1e-12);
  per_seed[2].pop_back();
  EXPECT_THROW(aggregate_seeds(per_seed), std::invalid_argument);
}

}  // namespace
}  // namespace gear::metrics
