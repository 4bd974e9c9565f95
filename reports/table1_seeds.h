// Table I across training seeds (the ablation issue): per variant and task the mean over
// seeds of success rate, SCD and primary error with 95 % Student-t intervals
// (metrics/seed_aggregate.h), the paper's row beside each, the per-seed rows, and the
// findings: each of the paper's ablation claims judged by our intervals.
//
// Where a variant has at least 3 seeds, also the interquartile mean of its success rates
// over (seed, task) with a 95 % stratified-bootstrap interval (SPEC §8, rliable):
// kIqmReps replicates from a fixed seed per variant, so a variant's interval does not
// depend on the other variants of the table.
//
// Verdicts (a claim "A > B"): supported when A's interval lies wholly above B's,
// contradicted when wholly below, "cannot tell" when they overlap, "not enough seeds" when
// either side has fewer than two seeds (no interval). Intervals are across training seeds
// only; the evaluation's own sampling error (Wilson, 4096 episodes) is much smaller.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "metrics/seed_aggregate.h"
#include "metrics/task_metrics.h"
#include "reports/paper_table.h"

namespace gear::reports {

// one trained policy's metrics on the suite
struct SeedRun {
  std::string variant;
  std::uint64_t seed = 0;
  std::string policy, policy_sha256;
  std::vector<metrics::SplitMetrics> metrics;  // every (task, split) of the suite
};

struct VariantSeeds {
  std::string variant;
  std::vector<std::uint64_t> seeds;
  std::vector<metrics::SeedAggregate> rows;  // per (task, split), across seeds
  metrics::MeanCI mean_success;              // per seed: the mean of the tasks' "all" SR
  metrics::IqmCI iqm_success;                // "all" SR over (seed, task), when has_iqm()
  bool has_iqm() const { return iqm_success.reps > 0; }  // made from >= 3 seeds
  const metrics::SeedAggregate* find(harness::Task t, metrics::Split s) const;
};

constexpr int kIqmReps = 50000;
constexpr std::uint64_t kIqmSeed = 20211229;  // the bootstrap's RNG seed, every variant

enum class Verdict { supported, contradicted, cannot_tell, not_enough_seeds, missing };
const char* to_string(Verdict v);

struct Finding {
  std::string claim;     // the paper's claim, in words
  std::string evidence;  // our numbers and the paper's
  Verdict verdict = Verdict::missing;
};

struct Table1 {
  std::vector<VariantSeeds> variants;  // in the order given
  std::vector<std::string> untrained;  // variants of the order without any run
  std::vector<SeedRun> runs;
  std::vector<Finding> findings;
};

// runs grouped by variant in `order` (variants without runs go to `untrained`). Success
// rate intervals are clipped to [0, 1] and SCD / error intervals at 0 (a t-interval of a
// bounded quantity from 2-3 seeds can reach past its range).
Table1 make_table1(const std::vector<SeedRun>& runs, const std::vector<std::string>& order);

// the claims judged (reports/table1_seeds.cpp lists them with the paper's section)
std::vector<Finding> judge_claims(const Table1& t, const PaperTable* paper);

// table1.md: the across-seed table with the paper's rows, the findings, the per-seed rows;
// `provenance` is appended as given (campaign, hashes, command)
std::string table1_markdown(const Table1& t, const PaperTable* paper, const std::string& provenance);
// table1.json: the same numbers, machine-readable
std::string table1_json(const Table1& t, const PaperTable* paper);
// plots/table1_success.png (its bytes): success rate per task, every variant, ours (mean
// and 95 % interval over seeds) beside the paper's
std::string table1_chart_png(const Table1& t, const PaperTable* paper);

}  // namespace gear::reports
