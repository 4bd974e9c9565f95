// Flies a maneuver sequence (harness/sequence.h) with any Policy: N repetitions side by
// side in one BatchSim, each with its own Sequencer and TaskTracker. When a trigger fires,
// the tracker begins the next step from the current state with the step's geometry (the
// policy sees the new command on the next observation). Repetition i draws its start
// perturbation and its randomised drone from Rng::stream(seed, i) only.
//
// Judgement of one repetition:
// - success: the last step was reached and flown for hold_last_s, and the task's success
//   criterion (harness/task.h) holds at that moment (hover: ‖p − p*‖ < 0.1 m and attitude
//   within 10°; rotate: mean radius error < 0.1 m over the step; ...).
// - failure: a physics termination (crash_low, nan, spin_out), a step that outlived its
//   timeout waiting for the next trigger (exit timeout), or the final criterion failing.
// Per step: reached, start/end time, done (its completion predicate held while active;
// rotate has none), time to done, and the task's primary error when the step ended.
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "harness/policy.h"
#include "harness/sequence.h"
#include "harness/sequence_log.h"
#include "physics/exit_status.h"

namespace gear::harness {

struct FlyOptions {
  int episodes = 1;
  bool randomize = false;   // perturb the start and randomise the drone per repetition
  std::uint64_t seed = 0;   // repetition i uses Rng::stream(seed, i)
  int threads = 0;          // <= 0: all cores
  int record_episodes = 1;  // repetitions 0..k-1 keep their flight log
  // manual events: timestamps (s since the start) shared by every repetition ...
  std::vector<double> manual_times;
  // ... or, when set, newlines read live from stdin while one repetition flies in real time
  bool manual_stdin = false;
};

struct StepResult {
  bool reached = false;
  double t_start_s = std::numeric_limits<double>::quiet_NaN();
  double t_end_s = std::numeric_limits<double>::quiet_NaN();
  bool done = false;  // completion predicate held while active
  double time_to_done_s = std::numeric_limits<double>::quiet_NaN();  // since the step began
  double error = std::numeric_limits<double>::quiet_NaN();           // primary error at its end
  bool criterion = false;  // the task's success criterion at its end
};

// a trigger that fired: step `step` began at t_s with the drone at p_w
struct TriggerEvent {
  double t_s = 0;
  int step = 0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
};

struct SequenceEpisode {
  int index = 0;
  bool success = false;
  ExitStatus exit = ExitStatus::running;
  Sequencer::Phase phase = Sequencer::Phase::running;
  int last_step = 0;  // step active when it ended
  double t_end_s = 0;
  std::string reason;  // one line: why it failed, or "ok"
  std::vector<StepResult> steps;
  std::vector<TriggerEvent> events;
  std::vector<FlightSample> log;  // recorded repetitions only (t = 0 first)
};

struct FlyResult {
  std::vector<SequenceEpisode> episodes;
  long long env_steps = 0;
  double wall_s = 0;
};

FlyResult fly_sequence(const Sequence& seq, const Policy& policy, const FlyOptions& options);

}  // namespace gear::harness
