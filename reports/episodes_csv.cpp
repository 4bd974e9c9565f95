// episodes.csv writer (reports/episodes_csv.h).
#include "reports/episodes_csv.h"

#include <sstream>

#include "reports/results_csv.h"

namespace gear::reports {
namespace {
// ten significant digits: far below any factor or error that matters, and rows stay short
// (results.csv keeps 17 for the aggregates)
std::string num(double v) { return csv_number(v, 10); }
}  // namespace

std::string episodes_csv(const EvalReport& r) {
  std::ostringstream out;
  out << "variant,label,policy,policy_sha256,scenario,scenario_sha256,task,episode,command,"
         "in_distribution,mass,inertia,motor_f_max,motor_tau,drag,wind_speed_m_s,"
         "gust_sigma_m_s,action_delay_ms,observation_delay_ms,bias_p_m,bias_v_m_s,bias_omega_rad_s,"
         "exit,success,error_name,error,return,steps\n";
  for (const auto& p : r.policies)
    for (const auto& run : p.runs) {
      const ScenarioRecord& sc = r.scenarios.at(run.scenario);
      const std::string head = csv_field(p.variant) + ',' + csv_field(p.label) + ',' +
                               csv_field(p.policy) + ',' + p.policy_sha256 + ',' +
                               csv_field(sc.name) + ',' + sc.sha256 + ',';
      for (const auto& e : run.episodes) {
        const harness::EpisodeConditions& c = e.conditions;
        out << head << harness::to_string(e.cmd.task) << ',' << e.index << ',' << num(e.cmd.scalar)
            << ',' << (e.in_distribution ? 1 : 0) << ',' << num(c.mass) << ',' << num(c.inertia)
            << ',' << num(c.motor_f_max) << ',' << num(c.motor_tau) << ',' << num(c.drag) << ','
            << num(c.wind_speed_m_s) << ',' << num(c.gust_sigma_m_s) << ','
            << num(c.action_delay_ms) << ',' << num(c.observation_delay_ms) << ',' << num(c.bias_p_m)
            << ',' << num(c.bias_v_m_s) << ',' << num(c.bias_omega_rad_s) << ','
            << to_string(e.exit) << ',' << (e.success ? 1 : 0) << ','
            << metrics::primary_error_name(e.cmd.task) << ',' << num(e.error) << ','
            << num(e.ret) << ',' << e.steps << '\n';
      }
    }
  return out.str();
}

}  // namespace gear::reports
