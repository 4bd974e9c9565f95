// Tests of harness/vec_env.cpp: determinism over thread counts, terminated vs truncated,
// final critic observations, auto-reset, task/command sampling, observation layout.
#include "harness/vec_env.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "harness/observation.h"

namespace gear::harness {
namespace {

// hover thrust of the nominal drone, zero rates, plus a small per-env wobble
Eigen::MatrixXf wobble_actions(int n, int step, const physics::QuadParams& p) {
  Eigen::MatrixXf a(obs::kActionDim, n);
  const float hover = static_cast<float>(2.0 * p.hover_thrust_n() / p.f_max_total_n() - 1.0);
  for (int i = 0; i < n; ++i) {
    a(0, i) = hover + 0.05f * std::sin(0.1f * step + i);
    a(1, i) = 0.02f * std::cos(0.07f * step + 2 * i);
    a(2, i) = 0.02f * std::sin(0.05f * step + 3 * i);
    a(3, i) = 0.0f;
  }
  return a;
}

TEST(VecEnv, IdenticalForOneAndTwoThreads) {
  TrainTasks cfg;
  cfg.task_params.horizon_s = 0.3;  // many resets within the test
  VecEnv one(cfg, 24, 1, 123), two(cfg, 24, 2, 123);
  ASSERT_EQ(one.threads(), 1);
  ASSERT_EQ(two.threads(), 2);
  int finished = 0;
  for (int step = 0; step < 120; ++step) {
    ASSERT_EQ(one.actor_obs(), two.actor_obs()) << step;
    ASSERT_EQ(one.critic_obs(), two.critic_obs()) << step;
    ASSERT_EQ(one.tasks(), two.tasks());
    const Eigen::MatrixXf a = wobble_actions(24, step, cfg.nominal);
    one.step(a);
    two.step(a);
    ASSERT_EQ(one.reward(), two.reward()) << step;
    ASSERT_EQ(one.terminated(), two.terminated());
    ASSERT_EQ(one.truncated(), two.truncated());
    ASSERT_EQ(one.finished().size(), two.finished().size());
    for (size_t k = 0; k < one.finished().size(); ++k) {
      EXPECT_EQ(one.finished()[k].ret, two.finished()[k].ret);
      EXPECT_EQ(one.finished()[k].exit, two.finished()[k].exit);
    }
    finished += static_cast<int>(one.finished().size());
  }
  EXPECT_GT(finished, 24 * 3);
  // a different seed gives different episodes
  VecEnv other(cfg, 24, 1, 124);
  EXPECT_NE(other.actor_obs(), VecEnv(cfg, 24, 2, 123).actor_obs());
}

TEST(VecEnv, HorizonTruncatesAndBootstrapsFromTheFinalState) {
  TrainTasks cfg;
  cfg.weight = {1, 0, 0, 0};
  cfg.task_params.horizon_s = 0.1;  // 10 policy steps
  const int n = 8;
  VecEnv env(cfg, n, 2, 5);
  Eigen::MatrixXf prev_critic;
  for (int step = 1; step <= 10; ++step) {
    prev_critic = env.critic_obs();
    env.step(wobble_actions(n, step, cfg.nominal));
    for (int i = 0; i < n; ++i) {
      EXPECT_FALSE(env.terminated()[i]);
      EXPECT_EQ(env.truncated()[i], step == 10 ? 1 : 0) << step;
    }
  }
  ASSERT_EQ(env.finished().size(), static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const FinishedEpisode& f = env.finished()[i];
    EXPECT_EQ(f.steps, 10);
    EXPECT_EQ(f.task, Task::hover);
    EXPECT_TRUE(f.exit == ExitStatus::success || f.exit == ExitStatus::timeout);
    EXPECT_GT(f.ret, 0);
    // the final state is ~one step from the previous one, the new episode is elsewhere
    const double to_final =
        (env.final_critic_obs().col(i).head(3) - prev_critic.col(i).head(3)).norm();
    const double to_new = (env.critic_obs().col(i).head(3) - prev_critic.col(i).head(3)).norm();
    EXPECT_LT(to_final, 0.1);
    EXPECT_GT(to_new, to_final);
  }
}

TEST(VecEnv, FallingIsTerminatedNotTruncated) {
  TrainTasks cfg;
  cfg.weight = {1, 0, 0, 0};
  const int n = 6;
  VecEnv env(cfg, n, 1, 9);
  Eigen::MatrixXf no_thrust = Eigen::MatrixXf::Zero(obs::kActionDim, n);
  no_thrust.row(0).setConstant(-1.0f);
  std::vector<int> ended_at(n, -1);
  for (int step = 1; step <= 300; ++step) {
    env.step(no_thrust);
    for (int i = 0; i < n; ++i) {
      EXPECT_FALSE(env.truncated()[i]);
      if (env.terminated()[i] && ended_at[i] < 0) ended_at[i] = step;
    }
    for (const FinishedEpisode& f : env.finished()) EXPECT_EQ(f.exit, ExitStatus::crash_low);
  }
  for (int i = 0; i < n; ++i) EXPECT_GT(ended_at[i], 0) << "env " << i << " never crashed";
}

TEST(VecEnv, ObservationLayoutAndNoise) {
  TrainTasks cfg;
  VecEnv env(cfg, 16, 1, 3);
  const Eigen::MatrixXf& a = env.actor_obs();
  const Eigen::MatrixXf& c = env.critic_obs();
  ASSERT_EQ(a.rows(), obs::kActorDim);
  ASSERT_EQ(c.rows(), obs::kCriticDim);
  for (int i = 0; i < 16; ++i) {
    const int t = static_cast<int>(env.tasks()[i]);
    for (int k = 0; k < kTaskCount; ++k) EXPECT_EQ(a(obs::kCmd + k, i), k == t ? 1.0f : 0.0f);
    // noise only on s_rel, and small
    EXPECT_LT((a.col(i).head(18) - c.col(i).head(18)).cwiseAbs().maxCoeff(), 0.3f);
    EXPECT_GT((a.col(i).head(18) - c.col(i).head(18)).cwiseAbs().maxCoeff(), 0.0f);
    EXPECT_EQ(a.col(i).tail(9), c.col(i).segment(18, 9));
    // randomised parameters within ±10 %, motor thrusts near hover share
    for (int k = 0; k < 8; ++k) EXPECT_LE(std::abs(c(obs::kParams + k, i)), 0.1f + 1e-6f);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(c(obs::kMotorThrust + k, i), 0.25 / 1.0225, 0.1);
  }
  // noise off: actor equals the clean head of the critic observation
  cfg.noise = ObservationNoise{0, 0, 0, 0};
  VecEnv clean(cfg, 4, 1, 3);
  EXPECT_EQ(clean.actor_obs(), clean.critic_obs().topRows(obs::kActorDim));
}

TEST(VecEnv, TaskWeightsAndRollCommands) {
  TrainTasks cfg;
  cfg.weight = {0, 0, 1, 0};
  VecEnv env(cfg, 64, 2, 11);
  bool seen[7] = {};
  for (int i = 0; i < 64; ++i) {
    EXPECT_EQ(env.tasks()[i], Task::roll);
    const float n = env.actor_obs()(obs::kCmdScalar, i);
    const float N = std::round(n);
    EXPECT_NEAR(n, N, 0.1f);  // remaining turns start near N (level start)
    EXPECT_NE(N, 0.0f);
    EXPECT_LE(std::abs(N), 3.0f);
    seen[static_cast<int>(N) + 3] = true;
  }
  for (int k : {0, 1, 2, 4, 5, 6}) EXPECT_TRUE(seen[k]) << k - 3;
  Rng rng(1);
  for (int k = 0; k < 200; ++k) {
    const double f = sample_train_command(Task::flip, CommandRange{4, 6}, rng);
    EXPECT_GE(f, 4);
    EXPECT_LE(f, 6);
    const double r = sample_train_command(Task::roll, CommandRange{1, 2}, rng);
    EXPECT_TRUE(r == 1 || r == 2);
  }
}

TEST(VecEnv, RejectsBadInput) {
  TrainTasks cfg;
  VecEnv env(cfg, 4, 1, 0);
  EXPECT_THROW(env.step(Eigen::MatrixXf::Zero(4, 3)), std::invalid_argument);
  EXPECT_THROW(env.set_curriculum(1.5), std::invalid_argument);
  cfg.weight = {0, 0, 0, 0};
  EXPECT_THROW(VecEnv(cfg, 4, 1, 0), std::invalid_argument);
  cfg.weight = {1, 1, 1, 1};
  cfg.cmd[1] = CommandRange{0, 5};  // flip rate must be > 0
  EXPECT_THROW(VecEnv(cfg, 4, 1, 0), std::invalid_argument);
}

TEST(VecEnv, CurriculumZeroRemovesRandomisation) {
  TrainTasks cfg;
  VecEnv env(cfg, 8, 1, 2);
  env.set_curriculum(0.0);
  env.reset_all();
  for (int i = 0; i < 8; ++i) {
    for (int k = 0; k < 8; ++k) EXPECT_EQ(env.critic_obs()(obs::kParams + k, i), 0.0f);
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(env.critic_obs()(obs::kMotorThrust + k, i), 0.25 * 0.46 * 9.81 / 4.625, 1e-5);
  }
}

}  // namespace
}  // namespace gear::harness

namespace gear::harness {
namespace {

// throughput of the training env alone (hover-thrust actions, all four tasks): run by
// hand with --gtest_also_run_disabled_tests; GEAR_ENVS / GEAR_STEPS size it
TEST(VecEnvThroughput, DISABLED_StepsPerSecond) {
  const int n = std::getenv("GEAR_ENVS") ? std::atoi(std::getenv("GEAR_ENVS")) : 4096;
  const int steps = std::getenv("GEAR_STEPS") ? std::atoi(std::getenv("GEAR_STEPS")) : 200;
  TrainTasks cfg;
  VecEnv env(cfg, n, 2, 1);
  const Eigen::MatrixXf a = wobble_actions(n, 0, cfg.nominal);
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) env.step(a);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("VecEnv %d envs x %d steps, 2 threads: %.0f env-steps/s wall, %.0f per CPU-s\n", n,
              steps, n * double(steps) / wall, n * double(steps) / cpu);
}

}  // namespace
}  // namespace gear::harness
