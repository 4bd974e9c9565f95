// Aggregation across training seeds (SPEC §8): mean with a 95 % Student-t interval for
// any number of seeds ≥ 2, and the interquartile mean (IQM) with a stratified-bootstrap
// percentile interval (Agarwal et al. 2021, rliable) for ≥ 3 seeds.
#pragma once
#include <vector>

#include "metrics/task_metrics.h"
#include "physics/rng.h"

namespace gear::metrics {

struct MeanCI {
  int n = 0;
  double mean = 0;
  double lo = 0, hi = 0;  // 95 % t-interval; lo = hi = mean when n == 1
};

// two-sided Student-t quantile t_{df}(1 − alpha/2), e.g. 12.706 for df 1, alpha 0.05
double student_t_quantile(int df, double alpha = 0.05);

// mean and 95 % t-interval of x; throws std::invalid_argument on empty or non-finite x
MeanCI mean_ci(const std::vector<double>& x);

// interquartile mean as rliable / scipy.stats.trim_mean(x, 0.25): sort, drop
// floor(n/4) values at each end, average the rest
double iqm(std::vector<double> x);

struct IqmCI {
  double iqm = 0;
  double lo = 0, hi = 0;  // percentile interval of the bootstrap distribution
  int reps = 0;
};

// scores[task][run]: every task holds the same number of runs (≥ 3). Each bootstrap
// replicate resamples the runs with replacement within every task (the strata), then
// takes the IQM of all resampled scores together. rng: explicit, so intervals repeat.
IqmCI iqm_stratified_bootstrap(const std::vector<std::vector<double>>& scores, Rng& rng,
                               int reps = 50000, double confidence = 0.95);

// one (task, split) across seeds
struct SeedAggregate {
  harness::Task task = harness::Task::hover;
  Split split = Split::all;
  MeanCI success_rate, scd, error_mean;
};

// per_seed[s] = the metrics of seed s (any order of rows); each (task, split) present in
// every seed is aggregated, in the row order of per_seed[0]. Throws when a seed lacks a
// row that seed 0 has.
std::vector<SeedAggregate> aggregate_seeds(const std::vector<std::vector<SplitMetrics>>& per_seed);

// IQM of success rate over seeds × tasks for one split, stratified by task
IqmCI success_rate_iqm(const std::vector<std::vector<SplitMetrics>>& per_seed, Split split,
                       Rng& rng, int reps = 50000);

}  // namespace gear::metrics
