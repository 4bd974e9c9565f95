// Tests of harness/sequence.cpp: each trigger kind switches at the right policy step on a
// scripted sequence of (time, completion) inputs; manual timestamps are deterministic;
// timeouts and the end of the last step.
#include "harness/sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace gear::harness {
namespace {

constexpr double kDt = 0.01;  // policy step

SequenceStep step(Task task, Trigger trigger, double timeout_s = 0) {
  SequenceStep s;
  s.cmd.task = task;
  s.name = std::string(to_string(task));
  s.trigger = trigger;
  s.timeout_s = timeout_s;
  return s;
}
Trigger after_previous() { return {TriggerKind::after_previous, 0, TimeBase::previous}; }
Trigger at(double t, TimeBase since) { return {TriggerKind::at_time, t, since}; }
Trigger manual() { return {TriggerKind::manual, 0, TimeBase::previous}; }
Trigger start() { return {TriggerKind::start, 0, TimeBase::previous}; }

// feeds the sequencer step by step; complete(k, t) scripts the active step's predicate,
// events lists manual event times; returns the policy-step index at which each step
// became active (0 for step 0) and the final phase
template <class Complete>
std::vector<int> run(const Sequence& seq, Complete complete, const std::vector<double>& events,
                     int max_steps, Sequencer::Phase* phase = nullptr) {
  Sequencer sq(seq);
  std::vector<int> switched_at{0};
  std::size_t next_event = 0;
  for (int j = 1; j <= max_steps && sq.phase() == Sequencer::Phase::running; ++j) {
    const double t = j * kDt;
    int n_events = 0;
    while (next_event < events.size() && events[next_event] <= t + 1e-9) {
      ++n_events;
      ++next_event;
    }
    const int k = sq.update(t, complete(sq.active(), t - sq.active_since_s()), n_events);
    if (k >= 0) {
      EXPECT_EQ(k, int(switched_at.size()));
      switched_at.push_back(j);
    }
  }
  if (phase) *phase = sq.phase();
  return switched_at;
}

TEST(Sequencer, AfterPreviousSwitchesOnTheStepTheCompletionHolds) {
  Sequence seq;
  seq.hold_last_s = 1.0;
  seq.steps = {step(Task::flip, start()), step(Task::flip, after_previous()),
               step(Task::hover, after_previous())};
  // step 0 completes 0.73 s after its start, step 1 after 0.50 s
  const auto complete = [](int k, double in_step) {
    return in_step >= (k == 0 ? 0.73 : 0.50) - 1e-9;
  };
  Sequencer::Phase phase;
  const auto sw = run(seq, complete, {}, 1000, &phase);
  ASSERT_EQ(sw.size(), 3u);
  EXPECT_EQ(sw[1], 73);
  EXPECT_EQ(sw[2], 73 + 50);
  // the last step is flown hold_last_s, then the sequence ends
  EXPECT_EQ(phase, Sequencer::Phase::finished);
}

TEST(Sequencer, AtTimeSincePreviousAndSinceStart) {
  Sequence seq;
  seq.hold_last_s = 0.5;
  // paper Combo: Roll, Flip 0.1 s later, Rotate 0.6 s later, Hover 1 s later
  seq.steps = {step(Task::roll, start()), step(Task::flip, at(0.1, TimeBase::previous)),
               step(Task::rotate, at(0.6, TimeBase::previous)),
               step(Task::hover, at(2.5, TimeBase::start))};
  const auto never = [](int, double) { return false; };
  const auto sw = run(seq, never, {}, 1000);
  ASSERT_EQ(sw.size(), 4u);
  EXPECT_EQ(sw[1], 10);
  EXPECT_EQ(sw[2], 70);
  EXPECT_EQ(sw[3], 250);  // since the start, not since the rotate began at 0.7 s
}

TEST(Sequencer, AtTimeSinceStartAlreadyPastFiresAtOnce) {
  Sequence seq;
  seq.hold_last_s = 0.2;
  seq.steps = {step(Task::flip, start()), step(Task::roll, after_previous()),
               step(Task::hover, at(0.3, TimeBase::start))};
  // step 0 takes 0.4 s, past the 0.3 s mark of step 2: step 2 follows one step later
  const auto complete = [](int k, double in_step) { return k == 0 && in_step >= 0.4 - 1e-9; };
  const auto sw = run(seq, complete, {}, 1000);
  ASSERT_EQ(sw.size(), 3u);
  EXPECT_EQ(sw[1], 40);
  EXPECT_EQ(sw[2], 41);
}

TEST(Sequencer, ManualFromTimestampsIsDeterministicAndIgnoresEarlyPresses) {
  Sequence seq;
  seq.hold_last_s = 0.5;
  seq.steps = {step(Task::hover, start()), step(Task::flip, manual()),
               step(Task::roll, after_previous()), step(Task::hover, manual())};
  // the flip (step 1) completes 0.2 s after it starts, the roll (step 2) 0.3 s after; the
  // press at 0.6 s comes during the flip, whose successor waits for its completion, not
  // for a press: it is ignored. The roll is done at 1.01 s and then waits for the press
  const auto complete = [](int k, double in_step) {
    return (k == 1 && in_step >= 0.2 - 1e-9) || (k == 2 && in_step >= 0.3 - 1e-9);
  };
  const std::vector<double> presses{0.505, 0.6, 1.5};
  const auto a = run(seq, complete, presses, 1000);
  const auto b = run(seq, complete, presses, 1000);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[1], 51);   // first policy step at or after 0.505 s
  EXPECT_EQ(a[2], 71);   // flip completes 0.2 s later
  EXPECT_EQ(a[3], 150);  // the press at 1.5 s, not the roll's completion
}

TEST(Sequencer, TimesOutWhenTheNextTriggerNeverComes) {
  Sequence seq;
  seq.hold_last_s = 1.0;
  seq.steps = {step(Task::flip, start(), 0.8), step(Task::hover, after_previous())};
  Sequencer::Phase phase;
  const auto sw = run(
      seq, [](int, double) { return false; }, {}, 1000, &phase);
  EXPECT_EQ(sw.size(), 1u);
  EXPECT_EQ(phase, Sequencer::Phase::timed_out);
}

TEST(Sequencer, DoneLatchesWithinAStepAndResetsOnSwitch) {
  Sequence seq;
  seq.hold_last_s = 1.0;
  seq.steps = {step(Task::hover, start()), step(Task::hover, at(0.5, TimeBase::previous))};
  Sequencer sq(seq);
  EXPECT_EQ(sq.update(0.1, true, 0), -1);
  EXPECT_TRUE(sq.active_done());
  EXPECT_EQ(sq.update(0.2, false, 0), -1);
  EXPECT_TRUE(sq.active_done());  // held once: stays done
  EXPECT_EQ(sq.update(0.5, false, 0), 1);
  EXPECT_FALSE(sq.active_done());
  EXPECT_DOUBLE_EQ(sq.active_since_s(), 0.5);
}

TEST(ManualTimes, ParsesCommentsAndRejectsDecreasingWithFileAndLine) {
  const std::string path = std::string(GEAR_BINARY_DIR) + "/sequence_test_manual.txt";
  {
    std::ofstream f(path);
    f << "# presses\n0.5\n\n  1.25  # second\n";
  }
  EXPECT_EQ(load_manual_times(path), (std::vector<double>{0.5, 1.25}));
  {
    std::ofstream f(path);
    f << "0.5\n0.4\n";
  }
  try {
    load_manual_times(path);
    FAIL() << "decreasing timestamps accepted";
  } catch (const SequenceError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":2:"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(path);
    f << "abc\n";
  }
  EXPECT_THROW(load_manual_times(path), SequenceError);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace gear::harness
