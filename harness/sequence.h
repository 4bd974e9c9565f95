// Maneuver sequences (SPEC §9, paper §V-C): primitives composed by switching commands.
// A Sequence is a start state and a list of steps; each step is a command with its
// geometry and the trigger that switches to it from the step before. The Sequencer is
// the trigger logic alone (no physics): fed once per policy step with the time, whether
// the active step's completion predicate holds, and the manual events that arrived, it
// says when to switch. harness/sequence_run.h flies it.
//
// File layout (JSON, scenarios/sequences/; loaded strictly by harness/sequence_json.cpp):
//   { "name": str, "description": str (optional), "seed": int (optional, 0),
//     "preset": str (optional, "gear_fpv"),
//     "start": {"position": [x, y, z], "velocity": [x, y, z] (optional), "yaw": rad (optional)},
//     "randomize": {"position_m", "velocity_m_s", "yaw_rad", "tilt_rad", "rate_rad_s",
//                   "physics_level"} (optional, each optional; used with --randomize),
//     "hold_last_s": s,
//     "steps": [ { "name": str (optional), "task": "hover|flip|roll|rotate",
//                  "scalar": x (flip ω rad/s, roll turns N, rotate v m/s; not for hover),
//                  hover:  "target": [x, y, z], "yaw": rad | "current" (optional, 0)
//                  rotate: "centre": [x, y, z]
//                  flip/roll: "start": [x, y, z] | "current" (optional, "current"),
//                             "plane_yaw": rad | "current" (optional, "current"),
//                  "trigger": "start" (step 0 only, optional there) | "after_previous" |
//                             "manual" | {"at_time": s, "since": "previous" | "start"},
//                  "timeout_s": s (optional: the task's default horizon) } ... ] }
// Errors (SequenceError) name the file, the step index and the key.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "harness/command.h"
#include "harness/task.h"

namespace gear::harness {

struct SequenceError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class TriggerKind {
  start,           // step 0: active from t = 0
  after_previous,  // the previous step's completion predicate holds (harness/task.h)
  at_time,         // a fixed time after the sequence start or the previous step's start
  manual,          // the next manual event (newline on stdin, or a timestamp file)
};
enum class TimeBase { start, previous };

struct Trigger {
  TriggerKind kind = TriggerKind::after_previous;
  double at_s = 0;                      // at_time: seconds after the base
  TimeBase since = TimeBase::previous;  // at_time: base
};

struct SequenceStep {
  std::string name;  // for reports; defaults to the task name
  Command cmd;
  // anchor_w: hover target / rotate centre / flip and roll start point; psi_w: hover yaw /
  // flip and roll plane yaw (rotate: the heading at the step's start)
  TaskGeometry geometry;
  bool anchor_from_state = false;  // flip/roll: start point = position when the step starts
  bool psi_from_state = false;     // yaw / plane yaw = heading when the step starts
  Trigger trigger;
  double timeout_s = 0;  // the step may stay active at most this long (s); 0: task horizon
};

struct SequenceStart {
  Eigen::Vector3d p_w = Eigen::Vector3d(0, 0, 2);  // position, world (m)
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();   // velocity, world (m/s)
  double yaw_rad = 0;                              // heading, level attitude
};

// per-repetition perturbations with --randomize (each U[0, value] in magnitude)
struct SequenceRandomization {
  double position_m = 0.1;     // start offset, uniform in a ball
  double velocity_m_s = 0.1;   // start speed, random direction
  double yaw_rad = 0.1;        // start heading, ±
  double tilt_rad = 0.05;      // start tilt, random horizontal axis
  double rate_rad_s = 0.1;     // start body rates, random axis
  double physics_level = 1.0;  // domain randomisation level (physics/randomization.h)
};

struct Sequence {
  std::string path, sha256, name, description;
  std::uint64_t seed = 0;
  std::string preset = "gear_fpv";
  SequenceStart start;
  SequenceRandomization randomize;
  double hold_last_s = 3.0;  // the last step is flown this long, then judged (s)
  std::vector<SequenceStep> steps;
  TaskParams task_params;  // SPEC defaults (not in the file)
};

// throws SequenceError naming file, step index and key
Sequence load_sequence(const std::string& path);
// the same checks on an in-memory document (path only names it in messages)
Sequence parse_sequence(const std::string& json_text, const std::string& path);

// the time a step may stay active: its timeout_s, else the task's default horizon
double step_timeout_s(const SequenceStep& step, const TaskParams& params);

// manual events as timestamps (s since sequence start, strictly increasing), one per
// line; blank lines and '#' comments allowed; errors name file and line
std::vector<double> load_manual_times(const std::string& path);

class Sequencer {
 public:
  enum class Phase {
    running,    // a step is active
    finished,   // the last step has been flown for hold_last_s
    timed_out,  // a step stayed active beyond its timeout without being switched away
  };

  explicit Sequencer(const Sequence& seq);  // keeps a reference: seq must outlive it
  void reset();                             // step 0 active at t = 0

  // after each policy step, at time t_s (since the sequence start): active_complete says
  // whether the active step's completion predicate holds now; manual_events counts the
  // manual events in (previous t, t_s]. A manual event advances only when the next step
  // waits for one (events at other times are ignored, as a button press would be). At most
  // one switch per call. Returns the index of the step that became active, or -1.
  int update(double t_s, bool active_complete, int manual_events);

  int active() const { return active_; }
  double active_since_s() const { return since_s_; }
  Phase phase() const { return phase_; }
  // the active step's completion predicate has held at some point while it was active
  bool active_done() const { return done_; }

 private:
  const Sequence& seq_;
  int active_ = 0;
  double since_s_ = 0;
  bool done_ = false;
  Phase phase_ = Phase::running;
};

constexpr const char* to_string(Sequencer::Phase p) {
  switch (p) {
    case Sequencer::Phase::running:
      return "running";
    case Sequencer::Phase::finished:
      return "finished";
    case Sequencer::Phase::timed_out:
      return "timed_out";
  }
  return "?";
}

}  // namespace gear::harness
