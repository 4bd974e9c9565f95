// Evaluating policies on scenarios into a report: what `gear eval`, `gear check` and `gear
// ablate eval` share (cli/cmd_eval.cpp, cli/cmd_ablate.cpp). Every input (scenarios,
// policy files, the output directory) is validated before the first episode runs.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "reports/eval_report.h"

namespace gear::cli {

struct EvalArgs {
  std::vector<std::string> policies;
  std::vector<std::string> labels;    // row label per policy ("" list: the variant's name)
  std::vector<std::string> scenarios;
  int episodes = -1;                  // < 0: each scenario's own count
  std::optional<std::uint64_t> seed;  // overrides each scenario's seed
  int threads = 0;                    // <= 0: all cores
  int record = 6;                     // episodes per scenario that keep a trajectory
  std::string out;
  std::string paper_table;
  bool plots = true;
  std::string command_line;           // recorded in the report ("": rebuilt from the above)
  bool local = false;                 // this process alone runs every episode, also under
                                      // mpirun (each rank of ablate train its own run)
};

// validates everything, runs every policy on every scenario, returns the report; `sub`
// names the subcommand in the recorded command line; an empty `out` is not checked (the
// caller writes no report)
reports::EvalReport evaluate(const EvalArgs& a, const std::string& sub);

// writes the report into a.out, all or nothing, with extra files (name, content)
void write(const reports::EvalReport& report, const EvalArgs& a,
           std::vector<std::pair<std::string, std::string>> extra = {});

}  // namespace gear::cli
