// table1.json (reports/table1_seeds.h): the across-seed Table I, the per-seed rows and the
// findings, machine-readable.
#include <nlohmann/json.hpp>

#include "reports/table1_seeds.h"

namespace gear::reports {

namespace {

using nlohmann::json;

json ci(const metrics::MeanCI& m) { return {{"n", m.n}, {"mean", m.mean}, {"lo", m.lo}, {"hi", m.hi}}; }

}  // namespace

std::string table1_json(const Table1& t, const PaperTable* paper) {
  json j;
  j["interval"] = "95 % Student-t across training seeds";
  j["iqm_interval"] = "95 % stratified-bootstrap percentile interval, seeds resampled within each task";
  j["variants"] = json::array();
  for (const VariantSeeds& v : t.variants) {
    json jv = {{"variant", v.variant}, {"seeds", v.seeds}, {"mean_success_rate", ci(v.mean_success)}};
    // null below 3 seeds
    jv["iqm_success_rate"] = v.has_iqm() ? json{{"iqm", v.iqm_success.iqm},
                                              {"lo", v.iqm_success.lo},
                                              {"hi", v.iqm_success.hi},
                                              {"reps", v.iqm_success.reps},
                                              {"bootstrap_seed", kIqmSeed}}
                                       : json(nullptr);
    jv["rows"] = json::array();
    for (const metrics::SeedAggregate& a : v.rows) {
      jv["rows"].push_back({{"task", std::string(harness::to_string(a.task))},
                            {"split", std::string(metrics::to_string(a.split))},
                            {"success_rate", ci(a.success_rate)},
                            {"scd", ci(a.scd)},
                            {"error_mean", ci(a.error_mean)},
                            {"error_name", std::string(metrics::primary_error_name(a.task))}});
    }
    if (const PaperRow* p = paper ? paper->find(v.variant) : nullptr) {
      json jp = json::object();
      for (harness::Task k : harness::kAllTasks) {
        const PaperCell& c = p->task[static_cast<int>(k)];
        if (c.present) jp[std::string(harness::to_string(k))] = {{"success_pct", c.success_pct}, {"scd", c.scd}, {"error", c.error}};
      }
      jv["paper"] = jp;
    }
    j["variants"].push_back(jv);
  }
  j["runs"] = json::array();
  for (const SeedRun& r : t.runs) {
    json jr = {{"variant", r.variant}, {"seed", r.seed}, {"policy", r.policy}, {"policy_sha256", r.policy_sha256}};
    jr["success_rate"] = json::object();
    for (const auto& m : r.metrics)
      if (m.split == metrics::Split::all) jr["success_rate"][std::string(harness::to_string(m.task))] = m.success_rate;
    j["runs"].push_back(jr);
  }
  j["findings"] = json::array();
  for (const Finding& f : t.findings)
    j["findings"].push_back({{"claim", f.claim}, {"evidence", f.evidence}, {"verdict", to_string(f.verdict)}});
  if (paper) j["paper_table"] = paper->path;
  return j.dump(2) + "\n";
}

}  // namespace gear::reports
