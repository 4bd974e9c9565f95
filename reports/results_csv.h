// results.csv: one row per variant × task × split (SPEC §8), the same numbers as
// results.json for spreadsheets and plotting scripts.
#pragma once
#include <string>

#include "reports/eval_report.h"

namespace gear::reports {

// header + rows, RFC 4180 quoting where a field needs it
std::string results_csv(const EvalReport& report);

// one CSV field: quoted (RFC 4180) when it holds a comma, quote or line break
std::string csv_field(const std::string& s);
// a number with that many significant digits (17: reads back to the same double)
std::string csv_number(double v, int digits = 17);

}  // namespace gear::reports
