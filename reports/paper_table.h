// The paper's Table I (paper/table1.json): per variant and task, success rate (%), SCD
// and the primary error, printed beside our numbers in summary.md. The file is read at
// run time; reports/paper_table1.json is a committed copy so a clean clone has it.
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "harness/command.h"

namespace gear::reports {

struct PaperCell {
  bool present = false;
  double success_pct = 0, scd = 0, error = 0;
};

struct PaperRow {
  std::string variant;
  std::array<PaperCell, harness::kTaskCount> task;  // indexed by harness::Task
};

struct PaperTable {
  std::string path;    // file read
  std::string source;  // the file's "source" note
  std::vector<PaperRow> rows;  // paper order
  const PaperRow* find(const std::string& variant) const;
};

// strict parse; throws std::runtime_error naming the file and key
PaperTable load_paper_table(const std::string& path);

// the table to use: `explicit_path` when non-empty (must exist), else the first readable
// of ../shared/paper/table1.json and reports/paper_table1.json relative to the working
// directory, then the same relative to the executable's directory's parent. nullopt when
// none is found (the summary then says so).
std::optional<std::string> find_paper_table(const std::string& explicit_path);

}  // namespace gear::reports
