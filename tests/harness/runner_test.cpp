// Tests of harness/runner.cpp: identical episode results for any thread count and batch
// size, episode bookkeeping (indices, ID/OOD, trajectories, step counts).
#include "harness/runner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "harness/geometric_controller.h"

namespace gear::harness {
namespace {

Scenario smoke(const char* task) {
  return load_scenario(std::string(GEAR_SOURCE_DIR) + "/scenarios/smoke/" + task + ".json");
}

TEST(Runner, IdenticalForThreadCountsAndBatchSizes) {
  for (const char* task : {"hover", "flip", "roll"}) {
    const Scenario sc = smoke(task);
    const GeometricController geo(physics::preset(sc.preset), sc.task_params);
    RunOptions a;
    a.threads = 1;
    a.batch = 20;
    a.episodes = 20;
    RunOptions b = a;
    b.threads = 2;
    b.batch = 7;  // slots refill in a different pattern
    const RunResult ra = run_scenario(sc, geo, a), rb = run_scenario(sc, geo, b);
    ASSERT_EQ(ra.episodes.size(), 20u);
    ASSERT_EQ(rb.episodes.size(), 20u);
    EXPECT_EQ(ra.env_steps, rb.env_steps);
    long long steps = 0;
    for (int i = 0; i < 20; ++i) {
      const EpisodeResult &x = ra.episodes[i], &y = rb.episodes[i];
      EXPECT_EQ(x.index, i);
      EXPECT_EQ(y.index, i);
      EXPECT_EQ(x.cmd.scalar, y.cmd.scalar);
      EXPECT_EQ(x.exit, y.exit) << task << " " << i;
      EXPECT_EQ(x.success, y.success);
      EXPECT_EQ(x.ret, y.ret);
      EXPECT_EQ(x.error, y.error);
      EXPECT_EQ(x.steps, y.steps);
      EXPECT_EQ(x.in_distribution, sc.cmd_values.empty()
                                       ? (x.cmd.scalar >= sc.train.lo && x.cmd.scalar <= sc.train.hi)
                                       : std::abs(x.cmd.scalar) <= 3);
      steps += x.steps;
    }
    EXPECT_EQ(ra.env_steps, steps);
  }
}

TEST(Runner, RecordsTrajectoriesOfTheFirstEpisodes) {
  const Scenario sc = smoke("hover");
  const GeometricController geo(physics::preset(sc.preset), sc.task_params);
  RunOptions opt;
  opt.threads = 2;
  opt.episodes = 5;
  opt.record_trajectories = 2;
  const RunResult r = run_scenario(sc, geo, opt);
  for (int i = 0; i < 5; ++i) {
    const EpisodeResult& e = r.episodes[i];
    if (i < 2) {
      // one sample per step plus the final state
      ASSERT_EQ(static_cast<int>(e.trajectory.size()), e.steps + 1);
      EXPECT_DOUBLE_EQ(e.trajectory.back().t_s, e.steps * 0.01);
      EXPECT_TRUE(e.trajectory.front().p_des_w.isApprox(e.trajectory.back().p_des_w));
      EXPECT_NEAR((e.trajectory.back().p_w - e.trajectory.back().p_des_w).norm(), e.error, 1e-12);
    } else {
      EXPECT_TRUE(e.trajectory.empty());
    }
    EXPECT_EQ(e.steps, 500);  // hover horizon 5 s
  }
  EXPECT_GT(r.wall_s, 0);
}

// flies the geometric controller for `finite_steps` steps of each episode, then outputs NaN
// (memory row 0 counts the steps; the rest is the controller's own memory)
class DivergingPolicy : public Policy {
 public:
  DivergingPolicy(const GeometricController& geo, int finite_steps)
      : geo_(geo), finite_steps_(finite_steps) {}
  std::string name() const override { return "diverging"; }
  void act(const Eigen::Ref<const Eigen::MatrixXf>&, Eigen::Ref<Eigen::MatrixXf>) const override {}
  int memory_dim() const override { return 1 + geo_.memory_dim(); }
  void act_with_memory(const Eigen::Ref<const Eigen::MatrixXf>& obs,
                       Eigen::Ref<Eigen::MatrixXf> memory,
                       Eigen::Ref<Eigen::MatrixXf> action) const override {
    geo_.act_with_memory(obs, memory.bottomRows(geo_.memory_dim()), action);
    for (Eigen::Index j = 0; j < obs.cols(); ++j)
      if (memory(0, j)++ >= finite_steps_) action.col(j).setConstant(std::nanf(""));
  }

 private:
  const GeometricController& geo_;
  int finite_steps_;
};

// an episode that ends in a non-finite state reports the error of its last finite state,
// not 0 (which would be the best error there is and lower SCD and the mean error)
TEST(Runner, NanExitReportsTheErrorOfTheLastFiniteState) {
  const Scenario sc = smoke("hover");
  const GeometricController geo(physics::preset(sc.preset), sc.task_params);
  RunOptions opt;
  opt.threads = 1;
  opt.episodes = 4;
  opt.record_trajectories = 4;
  for (int finite_steps : {0, 30}) {
    const DivergingPolicy policy(geo, finite_steps);
    const RunResult r = run_scenario(sc, policy, opt);
    for (const EpisodeResult& e : r.episodes) {
      ASSERT_EQ(e.exit, ExitStatus::nan) << finite_steps;
      EXPECT_FALSE(e.success);
      const TrajectorySample* last = nullptr;
      for (const TrajectorySample& t : e.trajectory)
        if (t.p_w.allFinite()) last = &t;
      ASSERT_NE(last, nullptr);
      EXPECT_TRUE(std::isfinite(e.error));
      EXPECT_GT(e.error, 0.01);  // smoke hover starts away from the target
      // before the first step the tracker holds the drawn start, the trajectory Bullet's
      // single-precision copy of it
      const double tol = finite_steps == 0 ? 1e-6 : 1e-12;
      EXPECT_NEAR(e.error, (last->p_w - last->p_des_w).norm(), tol) << finite_steps;
    }
  }
}

TEST(Runner, EpisodeCountOverrideAndBadBatch) {
  const Scenario sc = smoke("flip");
  const GeometricController geo(physics::preset(sc.preset), sc.task_params);
  RunOptions opt;
  opt.episodes = 3;
  EXPECT_EQ(run_scenario(sc, geo, opt).episodes.size(), 3u);
  opt.batch = 0;
  EXPECT_THROW(run_scenario(sc, geo, opt), std::invalid_argument);
}

}  // namespace
}  // namespace gear::harness
