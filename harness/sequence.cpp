// Trigger logic of maneuver sequences (harness/sequence.h) and the manual-event file.
#include "harness/sequence.h"

#include <charconv>
#include <cmath>
#include <fstream>

namespace gear::harness {
namespace {
// policy steps land on multiples of 10 ms in floating point: compare times with slack
constexpr double kTimeEps = 1e-9;
}  // namespace

double step_timeout_s(const SequenceStep& step, const TaskParams& params) {
  if (step.timeout_s > 0) return step.timeout_s;
  return params.horizon_s > 0 ? params.horizon_s : default_horizon_s(step.cmd.task);
}

std::vector<double> load_manual_times(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SequenceError(path + ": cannot open the manual timestamp file");
  std::vector<double> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const std::size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    const std::size_t e = line.find_last_not_of(" \t\r");
    const std::string cell = line.substr(b, e - b + 1);
    double t = 0;
    const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), t);
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (r.ec != std::errc() || r.ptr != cell.data() + cell.size() || !std::isfinite(t) || t < 0)
      throw SequenceError(where + "'" + cell +
                          "' is not a timestamp (seconds since the sequence start, ≥ 0)");
    if (!out.empty() && t <= out.back())
      throw SequenceError(where + "timestamp " + cell + " does not increase");
    out.push_back(t);
  }
  return out;
}

Sequencer::Sequencer(const Sequence& seq) : seq_(seq) {
  if (seq.steps.empty()) throw SequenceError(seq.path + ": the sequence has no steps");
  reset();
}

void Sequencer::reset() {
  active_ = 0;
  since_s_ = 0;
  done_ = false;
  phase_ = Phase::running;
}

int Sequencer::update(double t_s, bool active_complete, int manual_events) {
  if (phase_ != Phase::running) return -1;
  if (active_complete) done_ = true;
  const int last = int(seq_.steps.size()) - 1;
  if (active_ == last) {
    if (t_s - since_s_ >= seq_.hold_last_s - kTimeEps) phase_ = Phase::finished;
    return -1;
  }
  const Trigger& tr = seq_.steps[active_ + 1].trigger;
  bool fire = false;
  switch (tr.kind) {
    case TriggerKind::start:
      break;  // rejected by the loader after step 0
    case TriggerKind::after_previous:
      fire = active_complete;
      break;
    case TriggerKind::at_time: {
      const double base = tr.since == TimeBase::start ? 0.0 : since_s_;
      fire = t_s >= base + tr.at_s - kTimeEps;
      break;
    }
    case TriggerKind::manual:
      fire = manual_events > 0;
      break;
  }
  if (fire) {
    ++active_;
    since_s_ = t_s;
    done_ = false;
    return active_;
  }
  if (t_s - since_s_ >= step_timeout_s(seq_.steps[active_], seq_.task_params) - kTimeEps)
    phase_ = Phase::timed_out;
  return -1;
}

}  // namespace gear::harness
