// results.csv writer.
#include "reports/results_csv.h"

#include <cstdio>
#include <sstream>

namespace gear::reports {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csv_number(double v, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

namespace {
std::string num(double v) { return csv_number(v); }
}  // namespace

std::string results_csv(const EvalReport& r) {
  std::ostringstream out;
  out << "variant,label,policy,scenario,task,split,episodes,successes,success_rate,"
         "success_ci_lo,success_ci_hi,scd,error_name,error_mean,return_mean,steps_mean";
  for (int s = 0; s < kExitStatusCount; ++s)
    out << ",exit_" << to_string(static_cast<ExitStatus>(s));
  out << "\n";
  for (const auto& p : r.policies)
    for (const auto& run : p.runs)
      for (const auto& m : run.metrics) {
        out << csv_field(p.variant) << ',' << csv_field(p.label) << ',' << csv_field(p.policy) << ','
            << csv_field(r.scenarios.at(run.scenario).name) << ',' << harness::to_string(m.task)
            << ',' << metrics::to_string(m.split) << ',' << m.episodes << ',' << m.successes
            << ',' << num(m.success_rate) << ',' << num(m.success_ci.lo) << ','
            << num(m.success_ci.hi) << ',' << num(m.scd) << ','
            << metrics::primary_error_name(m.task) << ',' << num(m.error_mean) << ','
            << num(m.return_mean) << ',' << num(m.steps_mean);
        for (int s = 0; s < kExitStatusCount; ++s) out << ',' << m.exit_counts[s];
        out << "\n";
      }
  return out.str();
}

}  // namespace gear::reports
