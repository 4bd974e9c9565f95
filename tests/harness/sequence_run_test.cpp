// Tests of harness/sequence_run.cpp: triggers fire at the policy step they should in a
// real flight, manual timestamps drive it, a crash ends it with its exit status, and
// randomised repetitions do not depend on the thread count.
#include "harness/sequence_run.h"

#include <gtest/gtest.h>

#include "harness/geometric_controller.h"
#include "harness/observation.h"
#include "physics/quad_params.h"

namespace gear::harness {
namespace {

// constant collective thrust, zero body rates
class ConstantThrust final : public Policy {
 public:
  explicit ConstantThrust(double f_sum_n)
      : a_(normalized_action(f_sum_n, Eigen::Vector3d::Zero(), physics::gear_fpv())) {}
  std::string name() const override { return "constant"; }
  void act(const Eigen::Ref<const Eigen::MatrixXf>& obs,
           Eigen::Ref<Eigen::MatrixXf> action) const override {
    for (Eigen::Index i = 0; i < obs.cols(); ++i) action.col(i) = a_.cast<float>();
  }

 private:
  Eigen::Vector4d a_;
};

SequenceStep hover_step(Trigger tr, const Eigen::Vector3d& target) {
  SequenceStep s;
  s.name = "hover";
  s.cmd.task = Task::hover;
  s.geometry.anchor_w = target;
  s.trigger = tr;
  return s;
}

Sequence three_hovers() {
  Sequence seq;
  seq.path = "(test)";
  seq.start.p_w = {0, 0, 3};
  seq.hold_last_s = 0.5;
  const Eigen::Vector3d p(0, 0, 3);
  seq.steps = {hover_step({TriggerKind::start, 0, TimeBase::previous}, p),
               hover_step({TriggerKind::at_time, 0.3, TimeBase::previous}, p),
               hover_step({TriggerKind::at_time, 1.0, TimeBase::start}, p)};
  return seq;
}

TEST(FlySequence, AtTimeTriggersFireOnTheirPolicyStep) {
  const Sequence seq = three_hovers();
  const ConstantThrust hold(physics::gear_fpv().hover_thrust_n());
  FlyOptions opt;
  const FlyResult r = fly_sequence(seq, hold, opt);
  ASSERT_EQ(r.episodes.size(), 1u);
  const SequenceEpisode& e = r.episodes[0];
  ASSERT_EQ(e.events.size(), 3u);
  EXPECT_NEAR(e.events[1].t_s, 0.3, 1e-9);
  EXPECT_NEAR(e.events[2].t_s, 1.0, 1e-9);
  EXPECT_NEAR(e.t_end_s, 1.5, 1e-9);
  EXPECT_EQ(e.phase, Sequencer::Phase::finished);
  // hover thrust from a level start at rest stays at the target: the final hover succeeds
  EXPECT_TRUE(e.success) << e.reason;
  EXPECT_EQ(e.exit, ExitStatus::success);
  EXPECT_TRUE(e.steps[0].done);
  EXPECT_NEAR(e.steps[0].t_end_s, 0.3, 1e-9);
  // the log has one sample per policy step, the active step switching with the events
  ASSERT_EQ(e.log.size(), 151u);
  EXPECT_EQ(e.log[29].step, 0);
  EXPECT_EQ(e.log[30].step, 1);
  EXPECT_EQ(e.log[100].step, 2);
}

TEST(FlySequence, ManualTimestampsSwitch) {
  Sequence seq = three_hovers();
  seq.steps[1].trigger = {TriggerKind::manual, 0, TimeBase::previous};
  seq.steps[2].trigger = {TriggerKind::manual, 0, TimeBase::previous};
  const ConstantThrust hold(physics::gear_fpv().hover_thrust_n());
  FlyOptions opt;
  opt.manual_times = {0.255, 0.8};
  const FlyResult r = fly_sequence(seq, hold, opt);
  const SequenceEpisode& e = r.episodes[0];
  ASSERT_EQ(e.events.size(), 3u);
  EXPECT_NEAR(e.events[1].t_s, 0.26, 1e-9);
  EXPECT_NEAR(e.events[2].t_s, 0.80, 1e-9);
  EXPECT_NEAR(e.t_end_s, 1.30, 1e-9);
}

TEST(FlySequence, ACrashEndsWithItsExitStatus) {
  const Sequence seq = three_hovers();
  const ConstantThrust off(0.0);
  const FlyResult r = fly_sequence(seq, off, FlyOptions{});
  const SequenceEpisode& e = r.episodes[0];
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.exit, ExitStatus::crash_low);
  // fall from 3 m to the 0.2 m floor with the motors spinning down (τ = 17 ms) and
  // vertical drag 0.2 N·s/m on 0.46 kg, integrated by hand: 0.816 s, during step 1; the
  // crash is seen at the end of the policy step that crosses the floor
  EXPECT_EQ(e.last_step, 1);
  EXPECT_GE(e.t_end_s, 0.816 - 1e-9);
  EXPECT_LE(e.t_end_s, 0.816 + 0.01 + 1e-9);
  EXPECT_FALSE(e.steps[2].reached);
  EXPECT_NE(e.reason.find("crash_low during steps[1]"), std::string::npos) << e.reason;
}

TEST(FlySequence, RandomisedRepetitionsDoNotDependOnThreads) {
  Sequence seq = three_hovers();
  SequenceStep flip;
  flip.name = "flip";
  flip.cmd = {Task::flip, 5.0};
  flip.anchor_from_state = flip.psi_from_state = true;
  flip.trigger = {TriggerKind::at_time, 0.2, TimeBase::previous};
  seq.steps.insert(seq.steps.begin() + 1, flip);
  seq.steps[2].trigger = {TriggerKind::after_previous, 0, TimeBase::previous};
  seq.steps[3].trigger = {TriggerKind::at_time, 1.0, TimeBase::previous};
  seq.hold_last_s = 1.0;
  const GeometricController geo(physics::gear_fpv(), seq.task_params);
  FlyOptions opt;
  opt.episodes = 6;
  opt.randomize = true;
  opt.seed = 11;
  opt.threads = 1;
  const FlyResult a = fly_sequence(seq, geo, opt);
  opt.threads = 2;
  const FlyResult b = fly_sequence(seq, geo, opt);
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  bool differ = false;
  for (std::size_t i = 0; i < a.episodes.size(); ++i) {
    EXPECT_EQ(a.episodes[i].t_end_s, b.episodes[i].t_end_s);
    EXPECT_EQ(a.episodes[i].exit, b.episodes[i].exit);
    for (std::size_t k = 0; k < seq.steps.size(); ++k) {
      if (a.episodes[i].steps[k].reached) {
        EXPECT_EQ(a.episodes[i].steps[k].error, b.episodes[i].steps[k].error);
      }
    }
    // repetitions differ from each other (the randomisation is real)
    if (i > 0 && a.episodes[i].steps[1].error != a.episodes[0].steps[1].error) differ = true;
  }
  EXPECT_TRUE(differ);
  EXPECT_EQ(a.episodes[0].log.size(), b.episodes[0].log.size());
}

}  // namespace
}  // namespace gear::harness
