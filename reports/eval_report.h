// The data of one `gear eval` run, as the report writers see it: which policies were
// evaluated on which scenarios, the per-episode results (trajectories for a few), the
// per-task metrics, and the provenance (hashes, seeds, threads, build). One PolicyRecord
// per --policy, so an ablation is one report with one row per variant.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "harness/command.h"
#include "harness/episode.h"
#include "harness/train_tasks.h"
#include "metrics/task_metrics.h"

namespace gear::reports {

struct ScenarioRecord {
  std::string path, sha256, name;
  harness::Task task = harness::Task::hover;
  int episodes = 0;           // episodes actually run (after --episodes)
  std::uint64_t seed = 0;     // seed actually used (after --seed)
  harness::CommandRange cmd;    // range of the command scalar drawn (set: min..max)
  harness::CommandRange train;  // training range: the ID/OOD boundary
};

// one policy on one scenario
struct TaskRun {
  int scenario = 0;  // index into EvalReport::scenarios
  std::vector<harness::EpisodeResult> episodes;  // index order; first few carry trajectories
  std::vector<metrics::SplitMetrics> metrics;    // id / ood / all (metrics/task_metrics.h)
  long long env_steps = 0;
  double wall_s = 0;
};

struct PolicyRecord {
  std::string policy;         // as given: "geometric" or the file path
  std::string policy_sha256;  // of the policy file; empty for a built-in controller
  std::string variant;        // SPEC §6 variant name, or "geometric"
  std::string label;          // row label in tables: the variant, "classical control"
  std::vector<TaskRun> runs;  // one per scenario, scenario order
};

struct BuildInfo {
  std::string git_rev;
  std::string compiler;    // e.g. "GCC 12.2.0"
  std::string build_type;  // "Release" (NDEBUG) or "Debug"
  std::string simd;        // instruction-set extensions compiled in (AVX2, FMA, ...)
  std::string cpu;         // the CPU it ran on: /proc/cpuinfo model name, family, model, stepping
  std::string libc;        // the C library at run time (its libm decides exp, tanh, ... bit for bit)
};

struct EvalReport {
  std::vector<PolicyRecord> policies;
  std::vector<ScenarioRecord> scenarios;
  std::optional<std::uint64_t> seed;  // --seed, when it overrode the scenarios' seeds
  std::optional<int> episodes;        // --episodes, when it overrode the scenarios' counts
  int threads = 0;                    // worker threads used (per rank)
  int ranks = 1;                      // MPI ranks the episodes were split over
  BuildInfo build;
  std::string started_utc;  // ISO 8601
  std::string command_line;
  long long env_steps = 0;  // all policies, all scenarios
  double wall_s = 0;        // evaluation time (excluding report writing)
};

// the build this translation unit was compiled with (git_rev supplied by the caller) and
// the machine it runs on: a run repeats bit for bit only with the same build on the same
// kind of CPU (docs/training.md, "Reproducing a run")
BuildInfo this_build(const std::string& git_rev);

}  // namespace gear::reports
