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

// the same controller without its memory: act() only (what the runner calls for a policy
// whose memory_dim() is 0)
class Memoryless final : public Policy {
 public:
  explicit Memoryless(const Policy& p) : p_(p) {}
  std::string name() const override { return "memoryless"; }
  void act(const Eigen::Ref<const Eigen::MatrixXf>& o, Eigen::Ref<Eigen::MatrixXf> a) const override {
    p_.act(o, a);
  }

 private:
  const Policy& p_;
};

// a 25 % heavier drone: the PD law computes thrust for the nominal mass and sags by
// 0.25 g / kp_z ≈ 0.1 m, at the hover tolerance; the integral takes the sag out
TEST(GeometricController, IntegralActionHoldsAHeavierDrone) {
  const Scenario sc = load_scenario(std::string(GEAR_SOURCE_DIR) + "/scenarios/robustness/hover_mass_1.25.json");
  const GeometricController geo(physics::preset(sc.preset), sc.task_params);
  const Memoryless pd(geo);
  RunOptions opt;
  opt.threads = 2;
  opt.episodes = 128;
  auto rate_and_error = [&](const Policy& p) {
    const RunResult r = run_scenario(sc, p, opt);
    double k = 0, err = 0;
    for (const auto& e : r.episodes) k += e.success, err += e.error;
    return std::pair(k / r.episodes.size(), err / r.episodes.size());
  };
  const auto [sr_i, err_i] = rate_and_error(geo);
  const auto [sr_pd, err_pd] = rate_and_error(pd);
  EXPECT_GE(sr_i, 0.95);
  EXPECT_LT(err_i, 0.5 * err_pd);
  EXPECT_LT(sr_pd, sr_i);
}

// the integral is bounded (anti-windup) and only grows near the target and slowly moving
TEST(GeometricController, IntegralIsClampedAndGated) {
  const physics::QuadParams n = physics::gear_fpv();
  const GeometricGains k;
  const GeometricController geo(n, TaskParams{}, k);
  Eigen::MatrixXf o = Eigen::MatrixXf::Zero(obs::kActorDim, 1);
  for (int i = 0; i < 3; ++i) o(obs::kRRel + 4 * i, 0) = 1;  // level, facing the reference
  o(obs::kCmd + 0, 0) = 1;                                  // hover
  o(obs::kPRel + 2, 0) = 0.3;                               // 0.3 m below the target
  Eigen::MatrixXf mem = Eigen::MatrixXf::Zero(3, 1), a(obs::kActionDim, 1);
  geo.act_with_memory(o, mem, a);
  EXPECT_NEAR(mem(2, 0), 0.3 * n.control.policy_dt_s, 1e-6);
  for (int i = 0; i < 100000; ++i) geo.act_with_memory(o, mem, a);
  EXPECT_NEAR(mem(2, 0), k.a_int_z_max_m_s2 / k.ki_z_1_s3, 1e-6);
  // far away or approaching fast: no integration
  Eigen::MatrixXf far = o, fast = o, m0 = Eigen::MatrixXf::Zero(3, 1), m1 = m0;
  far(obs::kPRel + 0, 0) = 3.0;
  fast(obs::kVRel + 0, 0) = 2.0;
  geo.act_with_memory(far, m0, a);
  geo.act_with_memory(fast, m1, a);
  EXPECT_EQ(m0.norm(), 0.0f);
  EXPECT_EQ(m1.norm(), 0.0f);
  // act() alone is the memoryless law: the same as zero memory that is then discarded
  Eigen::MatrixXf a0(obs::kActionDim, 1), a1(obs::kActionDim, 1);
  geo.act(far, a0);
  geo.act_with_memory(far, m0, a1);
  EXPECT_EQ(a0, a1);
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
