// Writes a whole evaluation report into an output directory, all or nothing: every file
// goes into a staging directory beside DIR, which then replaces DIR by rename. A failure
// leaves DIR as it was (absent, or the previous good results).
//   DIR/results.json, DIR/results.csv, DIR/summary.md, DIR/plots/*.png
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "reports/eval_report.h"

namespace gear::reports {

struct WriteOptions {
  std::string paper_table;  // "" = search (reports/paper_table.h)
  bool plots = true;
  // more files written into DIR with the rest: (name relative to DIR, content)
  std::vector<std::pair<std::string, std::string>> extra_files;
};

// Refuses (std::runtime_error naming DIR) an output directory that is a file, or a
// non-empty directory without results.json (not ours to replace). Call before the
// evaluation so a bad --out fails in seconds, not after the run.
void check_out_dir(const std::string& dir);

// writes everything; returns the files written, relative to DIR
std::vector<std::string> write_eval_report(const EvalReport& report, const std::string& dir,
                                           const WriteOptions& options = {});

}  // namespace gear::reports
