// summary.md: the evaluation as a person reads it. First a table laid out like the
// paper's Table I (rows = methods, per task: success rate %, SCD, primary error) with the
// paper's rows interleaved beside ours, then the per-split details (ID / OOD / all, with
// Wilson intervals and exit counts) and the provenance.
#pragma once
#include <string>

#include "reports/eval_report.h"
#include "reports/paper_table.h"

namespace gear::reports {

// paper may be null (no table found): the Table I section then holds only our rows
std::string summary_markdown(const EvalReport& report, const PaperTable* paper);

}  // namespace gear::reports
