// Evaluates any Policy on a Scenario: batched episodes over the simulator's threads.
// Episode i's RNG is Rng::stream(scenario.seed, i) so results do not depend on the
// thread count or batch size.
#pragma once
#include <vector>

#include "harness/episode.h"
#include "harness/policy.h"
#include "harness/scenario.h"

namespace gear::harness {

struct RunOptions {
  int episodes = -1;           // < 0: the scenario's count
  int threads = 0;             // <= 0: all cores
  int batch = 1024;            // episodes simulated side by side
  int record_trajectories = 6; // the first k episodes keep their trajectory
  // a block of the episodes (MPI ranks each run one, comm/comm.h): indices
  // [first, first + count); count < 0: to the last
  long long first = 0;
  long long count = -1;
};

struct RunResult {
  std::vector<EpisodeResult> episodes;  // the block's, in episode-index order
  long long env_steps = 0;              // policy steps simulated
  double wall_s = 0;
};

RunResult run_scenario(const Scenario& scenario, const Policy& policy,
                       const RunOptions& options);

}  // namespace gear::harness
