// train_log.csv layout (policies/trainer.h): one fixed column list, numbers printed with
// enough digits to tell runs apart, NaN as "nan" where a task had no finished episode.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "policies/trainer.h"

namespace gear::policies {

namespace {
const char* const kScalarColumns[] = {"iteration", "steps",      "wall_s",      "sps",        "rollout_s",
                                      "update_s",  "cpu_s",      "lr",         "curriculum",  "policy_loss", "value_loss",
                                      "entropy",   "kl",         "clip_frac",   "grad_norm",  "action_std", "guide_loss"};
const char* const kTaskColumns[] = {"return", "success", "length", "error", "episodes"};

void put(std::string& out, double x) {
  if (std::isnan(x)) {
    out += "nan";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  out += buf;
}
void put(std::string& out, std::int64_t x) { out += std::to_string(x); }
}  // namespace

std::vector<std::string> train_log_columns() {
  std::vector<std::string> cols(std::begin(kScalarColumns), std::end(kScalarColumns));
  for (harness::Task t : harness::kAllTasks) {
    for (const char* c : kTaskColumns) cols.push_back(std::string(harness::to_string(t)) + "_" + c);
  }
  return cols;
}

bool is_timing_column(const std::string& name) {
  return name == "wall_s" || name == "sps" || name == "rollout_s" || name == "update_s" || name == "cpu_s";
}

std::string train_log_header() {
  std::string out;
  for (const std::string& c : train_log_columns()) out += (out.empty() ? "" : ",") + c;
  return out;
}

std::string format_train_log_row(const TrainLogRow& r) {
  std::string out;
  auto sep = [&] { out += ','; };
  put(out, r.iteration);
  sep(), put(out, r.steps);
  sep(), put(out, r.wall_s);
  sep(), put(out, r.sps);
  sep(), put(out, r.rollout_s);
  sep(), put(out, r.update_s);
  sep(), put(out, r.cpu_s);
  sep(), put(out, r.lr);
  sep(), put(out, r.curriculum);
  sep(), put(out, r.policy_loss);
  sep(), put(out, r.value_loss);
  sep(), put(out, r.entropy);
  sep(), put(out, r.kl);
  sep(), put(out, r.clip_frac);
  sep(), put(out, r.grad_norm);
  sep(), put(out, r.action_std);
  sep(), put(out, r.guide_loss);
  for (int k = 0; k < harness::kTaskCount; ++k) {
    sep(), put(out, r.ret[k]);
    sep(), put(out, r.success[k]);
    sep(), put(out, r.length[k]);
    sep(), put(out, r.error[k]);
    sep(), put(out, r.episodes[k]);
  }
  return out;
}

}  // namespace gear::policies
