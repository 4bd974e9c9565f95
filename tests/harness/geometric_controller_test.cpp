// Tests of harness/geometric_controller.cpp: the classical controller flies the smoke
// scenarios through the runner (feasibility floors), acts column by column, and checks
// shapes. DISABLED_PaperSuite measures the full paper suite (run it by hand with
// --gtest_also_run_disabled_tests; it prints success rates, errors and env-steps/s).
#include "harness/geometric_controller.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <map>
#include <string>

#include "harness/observation.h"
#include "harness/runner.h"
#include "harness/scenario.h"

namespace gear::harness {
namespace {

struct Summary {
  double success = 0, error = 0;
  std::map<ExitStatus, int> exits;
  long long steps = 0;
  double wall_s = 0;
};

Summary fly(const std::string& file, int threads, int episodes = -1) {
  const Scenario sc = load_scenario(std::string(GEAR_SOURCE_DIR) + "/" + file);
  const GeometricController geo(physics::preset(sc.preset), sc.task_params);
  RunOptions opt;
  opt.threads = threads;
  opt.episodes = episodes;
  const std::clock_t c0 = std::clock();
  const RunResult r = run_scenario(sc, geo, opt);
  const double cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  Summary s;
  for (const EpisodeResult& e : r.episodes) {
    s.success += e.success;
    s.error += e.error;
    ++s.exits[e.exit];
  }
  if (std::getenv("GEAR_VERBOSE"))
    for (const EpisodeResult& e : r.episodes)
      if (!e.success)
        std::printf("  failed episode %d cmd %.3f exit %s error %.3f steps %d\n", e.index,
                    e.cmd.scalar, std::string(to_string(e.exit)).c_str(), e.error, e.steps);
  s.success /= r.episodes.size();
  s.error /= r.episodes.size();
  s.steps = r.env_steps;
  s.wall_s = r.wall_s;
  std::string ex;
  for (auto& [k, v] : s.exits) ex += std::string(to_string(k)) + "=" + std::to_string(v) + " ";
  std::printf(
      "%-28s success %6.2f %%  %s %.4f  exits: %s %lld steps, %.2f s wall = %.0f steps/s "
      "(%d threads; %.2f CPU-s = %.0f steps per CPU-s)\n",
      file.c_str(), 100 * s.success, std::string(error_name(sc.task)).c_str(), s.error,
      ex.c_str(), s.steps, s.wall_s, s.steps / s.wall_s, threads, cpu_s, s.steps / cpu_s);
  return s;
}

TEST(GeometricController, HoversTheSmokeScenario) {
  EXPECT_GE(fly("scenarios/smoke/hover.json", 2).success, 0.95);
}

TEST(GeometricController, FliesTheOtherSmokeScenarios) {
  // floors well below what it achieves (see the paper-suite numbers in the docs): they
  // catch a broken controller or task definition, not small regressions
  EXPECT_GE(fly("scenarios/smoke/flip.json", 2).success, 0.9);
  EXPECT_GE(fly("scenarios/smoke/roll.json", 2).success, 0.9);
  EXPECT_GE(fly("scenarios/smoke/rotate.json", 2).success, 0.9);
}

TEST(GeometricController, ActsColumnByColumn) {
  const GeometricController geo(physics::gear_fpv(), TaskParams{});
  Eigen::MatrixXf obs = Eigen::MatrixXf::Random(obs::kActorDim, 5);
  obs.block(obs::kCmd, 0, 5, 5).setZero();
  for (int i = 0; i < 5; ++i) obs(obs::kCmd + i % 4, i) = 1;
  Eigen::MatrixXf all(obs::kActionDim, 5), one(obs::kActionDim, 1);
  geo.act(obs, all);
  for (int i = 0; i < 5; ++i) {
    geo.act(obs.col(i), one);
    EXPECT_EQ(all.col(i), one.col(0));
    for (int k = 0; k < obs::kActionDim; ++k) EXPECT_LE(std::abs(all(k, i)), 1.0f);
  }
  Eigen::MatrixXf bad(obs::kActionDim, 4);
  EXPECT_THROW(geo.act(obs, bad), std::invalid_argument);
}

TEST(GeometricController, DISABLED_PaperSuite) {
  // GEAR_EPISODES limits the episodes per task (default: the scenario's 4096)
  const char* n = std::getenv("GEAR_EPISODES");
  for (const char* t : {"hover", "flip", "roll", "rotate"})
    fly(std::string("scenarios/paper/") + t + ".json", 2, n ? std::atoi(n) : -1);
}

}  // namespace
}  // namespace gear::harness
namespace gear::harness {
// prints every 5th sample of one episode: TRACE_SCENARIO=scenarios/... TRACE_EP=i
TEST(GeometricControllerTrace, DISABLED_Trace) {
  const char* f = std::getenv("TRACE_SCENARIO");
  if (!f) GTEST_SKIP() << "set TRACE_SCENARIO";
  const int ep = std::getenv("TRACE_EP") ? std::atoi(std::getenv("TRACE_EP")) : 0;
  const Scenario sc = load_scenario(std::string(GEAR_SOURCE_DIR) + "/" + f);
  const GeometricController geo(physics::preset(sc.preset), sc.task_params);
  RunOptions opt;
  opt.threads = 1;
  opt.episodes = ep + 1;
  opt.record_trajectories = ep + 1;
  const RunResult r = run_scenario(sc, geo, opt);
  const EpisodeResult& e = r.episodes[ep];
  std::printf("cmd %.3f exit %s err %.3f steps %d\n", e.cmd.scalar, std::string(to_string(e.exit)).c_str(), e.error, e.steps);
  for (size_t k = 0; k < e.trajectory.size(); k += 5) {
    const auto& t = e.trajectory[k];
    const Eigen::Vector3d z = t.q_wb.toRotationMatrix().col(2);
    std::printf("t %.2f p %6.2f %6.2f %6.2f pd %6.2f %6.2f %6.2f v %6.2f %6.2f %6.2f z %5.2f %5.2f %5.2f w %6.2f %6.2f %6.2f a %5.2f %5.2f %5.2f %5.2f\n", t.t_s,
      t.p_w.x(), t.p_w.y(), t.p_w.z(), t.p_des_w.x(), t.p_des_w.y(), t.p_des_w.z(), t.v_w.x(), t.v_w.y(), t.v_w.z(), z.x(), z.y(), z.z(),
      t.omega_b.x(), t.omega_b.y(), t.omega_b.z(), t.action[0], t.action[1], t.action[2], t.action[3]);
  }
}
}  // namespace gear::harness
