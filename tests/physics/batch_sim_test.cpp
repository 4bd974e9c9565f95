// Tests of physics/batch_sim.cpp: the closed loop (rate loop, mixer, lag, Bullet) over a
// batch: hover equilibrium, free fall with drag, SO(2) symmetry, determinism across thread
// counts, terminations, and the thread layout.
#include "physics/batch_sim.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <functional>
#include <vector>

#include "physics/randomization.h"
#include "physics/rng.h"

namespace gear::physics {
namespace {

constexpr double kPi = 3.14159265358979323846;

QuadState hover_state(const QuadParams& p, const Eigen::Vector3d& p_w) {
  QuadState s;
  s.p_w = p_w;
  s.motor_thrust_n.setConstant(p.hover_thrust_n() / 4);
  return s;
}

Eigen::Matrix4Xd hover_actions(const QuadParams& p, int n) {
  Eigen::Matrix4Xd a = Eigen::Matrix4Xd::Zero(4, n);
  a.row(0).setConstant(p.hover_thrust_n());
  return a;
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

TEST(BatchSim, HoverHoldsAltitudeAndAttitude) {
  const QuadParams p = gear_fpv();
  BatchSim sim(1, 1, p);
  const Eigen::Vector3d p0(0.3, -0.2, 2.0);
  sim.reset(0, p, hover_state(p, p0));
  const Eigen::Matrix4Xd a = hover_actions(p, 1);
  for (int k = 0; k < 200; ++k) {  // 2 s
    sim.step(a);
    ASSERT_EQ(sim.status(0), ExitStatus::running);
  }
  EXPECT_LT((sim.state(0).p_w - p0).norm(), 5e-3);
  EXPECT_LT(angle_between(sim.state(0).q_wb, Eigen::Quaterniond::Identity()), 0.5 * kPi / 180);
  EXPECT_NEAR(sim.state(0).motor_thrust_n.sum(), p.hover_thrust_n(), 1e-9);
}

TEST(BatchSim, StillIntegratedAfterTenSecondsOfHover) {
  const QuadParams p = gear_fpv();
  BatchSim sim(1, 1, p);
  sim.reset(0, p, hover_state(p, {0, 0, 2}));
  Eigen::Matrix4Xd a = hover_actions(p, 1);
  for (int k = 0; k < 1000; ++k) sim.step(a);  // 10 s at rest: Bullet would sleep it at 2 s
  const QuadState rest = sim.state(0);
  EXPECT_LT(rest.v_w.norm(), 1e-3);
  // a climb command must still move it: the lagged thrust rises toward 2 mg
  a(0, 0) = 2 * p.hover_thrust_n();
  for (int k = 0; k < 20; ++k) sim.step(a);
  const double tau = p.dynamics.motor_tau_s, t = 0.2, g = p.dynamics.gravity_m_s2;
  const double c = p.dynamics.drag_n_s_per_m.z() / p.dynamics.mass_kg;
  // v̇ = g (1 - e^{-t/tau}) - c v, v(0) = 0 (excess thrust m g rising through the lag)
  const double v_exact = g * (1 - std::exp(-c * t)) / c -
                         g * (std::exp(-t / tau) - std::exp(-c * t)) / (c - 1 / tau);
  // the simulator applies each substep's end-of-step lagged thrust: its lead of one dt
  // is worth up to g dt = 0.01 m/s here
  EXPECT_NEAR(sim.state(0).v_w.z(), v_exact, g * 1e-3);
}

// zero thrust: p̈ = g - (K/m) ṗ per axis, solved in closed form
TEST(BatchSim, FreeFallWithDragMatchesClosedForm) {
  QuadParams p = gear_fpv();
  p.termination.min_altitude_m = -1e6;
  BatchSim sim(1, 1, p);
  QuadState s0;
  s0.p_w = {1, -2, 50};
  s0.v_w = {2, -1, 0};
  s0.motor_thrust_n.setZero();
  sim.reset(0, p, s0);
  const Eigen::Matrix4Xd a = Eigen::Matrix4Xd::Zero(4, 1);
  const double t = 2.0, m = p.dynamics.mass_kg;
  for (int k = 0; k < 200; ++k) sim.step(a);
  Eigen::Vector3d p_exact, v_exact;
  for (int i = 0; i < 3; ++i) {
    const double c = p.dynamics.drag_n_s_per_m[i] / m;  // 1/s
    const double v_inf = i == 2 ? -p.dynamics.gravity_m_s2 / c : 0.0;
    const double e = std::exp(-c * t);
    v_exact[i] = v_inf + (s0.v_w[i] - v_inf) * e;
    p_exact[i] = s0.p_w[i] + v_inf * t + (s0.v_w[i] - v_inf) * (1 - e) / c;
  }
  const QuadState& s = sim.state(0);
  EXPECT_LT((s.p_w - p_exact).norm() / (p_exact - s0.p_w).norm(), 1e-3);
  EXPECT_LT((s.v_w - v_exact).norm() / v_exact.norm(), 1e-3);
  EXPECT_EQ(s.motor_thrust_n, Eigen::Vector4d::Zero());
  EXPECT_LT(s.omega_b.norm(), 1e-6);
}

// a tilted, moving, turning state at 3 m with uneven motor thrusts
QuadState random_flying_state(const QuadParams& p, Rng& rng) {
  QuadState s;
  s.p_w = {rng.symmetric(1), rng.symmetric(1), 3 + rng.symmetric(0.5)};
  s.v_w = {rng.symmetric(1), rng.symmetric(1), rng.symmetric(0.5)};
  s.q_wb = Eigen::Quaterniond(Eigen::AngleAxisd(
      0.4, Eigen::Vector3d(rng.symmetric(1), rng.symmetric(1), rng.symmetric(1)).normalized()));
  s.omega_b = {rng.symmetric(2), rng.symmetric(2), rng.symmetric(2)};
  s.motor_thrust_n = Eigen::Vector4d::Constant(p.hover_thrust_n() / 4) +
                     Eigen::Vector4d(rng.symmetric(0.3), rng.symmetric(0.3), rng.symmetric(0.3),
                                     rng.symmetric(0.3));
  return s;
}

Eigen::Vector4d random_action(const QuadParams& p, Rng& rng) {
  return {p.hover_thrust_n() * (1 + rng.symmetric(0.2)), rng.symmetric(3), rng.symmetric(3),
          rng.symmetric(3)};
}

// 1 s of random actions: env 2j gets u, its partner 2j + 1 gets partner(u); every env
// must still be flying at the end
void fly_pairs(BatchSim& sim, const QuadParams& p, Rng& rng,
               const std::function<Eigen::Vector4d(const Eigen::Vector4d&)>& partner) {
  Eigen::Matrix4Xd a(4, sim.size());
  for (int k = 0; k < 100; ++k) {
    for (int j = 0; 2 * j + 1 < sim.size(); ++j) {
      const Eigen::Vector4d u = random_action(p, rng);
      a.col(2 * j) = u;
      a.col(2 * j + 1) = partner(u);
    }
    sim.step(a);
  }
  for (int i = 0; i < sim.size(); ++i) ASSERT_EQ(sim.status(i), ExitStatus::running) << "env " << i;
}

// the same body-frame actions from a state rotated by a world yaw give the rotated trajectory
TEST(BatchSim, ClosedLoopIsSO2Equivariant) {
  const QuadParams p = gear_fpv();
  constexpr int kPairs = 4;
  BatchSim sim(2 * kPairs, 1, p);
  Rng rng(11);
  std::vector<Eigen::Matrix3d> Rz(kPairs);
  std::vector<Eigen::Vector3d> start(kPairs);
  for (int j = 0; j < kPairs; ++j) {
    const QuadState s = random_flying_state(p, rng);
    const Eigen::AngleAxisd yaw(rng.uniform(-kPi, kPi), Eigen::Vector3d::UnitZ());
    Rz[j] = yaw.toRotationMatrix();
    QuadState r = s;
    r.p_w = Rz[j] * s.p_w;
    r.v_w = Rz[j] * s.v_w;
    r.q_wb = Eigen::Quaterniond(yaw) * s.q_wb;  // body-frame ω_b and motors unchanged
    start[j] = s.p_w;
    sim.reset(2 * j, p, s);
    sim.reset(2 * j + 1, p, r);
  }
  fly_pairs(sim, p, rng, [](const Eigen::Vector4d& u) { return u; });
  for (int j = 0; j < kPairs; ++j) {
    const QuadState& s = sim.state(2 * j);
    const QuadState& r = sim.state(2 * j + 1);
    EXPECT_GT((s.p_w - start[j]).norm(), 0.3);  // it did fly somewhere
    EXPECT_LT((r.p_w - Rz[j] * s.p_w).norm(), 1e-3) << "pair " << j;
    EXPECT_LT((r.v_w - Rz[j] * s.v_w).norm(), 1e-2) << "pair " << j;
    EXPECT_LT((r.omega_b - s.omega_b).norm(), 1e-2) << "pair " << j;
  }
}

// reflection through the x-z plane (world and body y → −y): a mirrored state flown with the
// mirrored actions (ω_x, ω_z negated) gives the mirrored trajectory — motors 0↔3 and 1↔2
// swap, their spin directions with them. This is what the actor's reflection
// canonicalisation (policies/agent.h, AgentConfig::mirror) relies on.
TEST(BatchSim, ClosedLoopIsMirrorEquivariant) {
  const QuadParams p = gear_fpv();
  constexpr int kPairs = 4;
  BatchSim sim(2 * kPairs, 1, p);
  Rng rng(12);
  const Eigen::Matrix3d M = Eigen::Vector3d(1, -1, 1).asDiagonal();
  const Eigen::Vector3d axial(-1, 1, -1);  // how ω transforms
  std::vector<Eigen::Vector3d> start(kPairs);
  for (int j = 0; j < kPairs; ++j) {
    const QuadState s = random_flying_state(p, rng);
    QuadState r = s;
    r.p_w = M * s.p_w;
    r.v_w = M * s.v_w;
    r.q_wb = Eigen::Quaterniond(Eigen::Matrix3d(M * s.R_wb() * M));
    r.omega_b = axial.cwiseProduct(s.omega_b);
    r.motor_thrust_n = s.motor_thrust_n.reverse();  // 0↔3, 1↔2
    start[j] = s.p_w;
    sim.reset(2 * j, p, s);
    sim.reset(2 * j + 1, p, r);
  }
  fly_pairs(sim, p, rng, [](const Eigen::Vector4d& u) {
    return Eigen::Vector4d(u(0), -u(1), u(2), -u(3));
  });
  for (int j = 0; j < kPairs; ++j) {
    const QuadState& s = sim.state(2 * j);
    const QuadState& r = sim.state(2 * j + 1);
    EXPECT_GT((s.p_w - start[j]).norm(), 0.3);  // it did fly somewhere
    EXPECT_GT((r.omega_b - s.omega_b).norm(), 0.1);  // the pair is not trivially equal
    EXPECT_LT((r.p_w - M * s.p_w).norm(), 1e-3) << "pair " << j;
    EXPECT_LT((r.v_w - M * s.v_w).norm(), 1e-2) << "pair " << j;
    EXPECT_LT((r.omega_b - axial.cwiseProduct(s.omega_b)).norm(), 1e-2) << "pair " << j;
    EXPECT_LT((r.R_wb() - M * s.R_wb() * M).norm(), 1e-3) << "pair " << j;
  }
}

// randomised params and states, random actions: bit-identical for 1 and 2 threads
std::vector<QuadState> run_random_batch(int n_threads, std::uint64_t seed) {
  const QuadParams nominal = gear_fpv();
  constexpr int kEnvs = 13;  // odd: uneven ranges over the threads
  BatchSim sim(kEnvs, n_threads, nominal);
  for (int i = 0; i < kEnvs; ++i) {
    Rng rng = Rng::stream(seed, i);
    const QuadParams p = randomize(nominal, DomainRandomization{}, 1.0, rng);
    QuadState s;
    s.p_w = {rng.symmetric(2), rng.symmetric(2), 2 + rng.uniform()};
    s.v_w = {rng.symmetric(1), rng.symmetric(1), rng.symmetric(1)};
    s.q_wb = Eigen::Quaterniond(Eigen::AngleAxisd(rng.symmetric(0.5), Eigen::Vector3d::UnitX()));
    s.omega_b = {rng.symmetric(1), rng.symmetric(1), rng.symmetric(1)};
    s.motor_thrust_n.setConstant(p.hover_thrust_n() / 4);
    sim.reset(i, p, s);
  }
  Rng act(seed + 1000);
  Eigen::Matrix4Xd a(4, kEnvs);
  std::vector<QuadState> trace;
  for (int k = 0; k < 60; ++k) {
    for (int i = 0; i < kEnvs; ++i)
      a.col(i) = Eigen::Vector4d(act.uniform(2, 12), act.symmetric(5), act.symmetric(5),
                                 act.symmetric(5));
    sim.step(a);
    for (int i = 0; i < kEnvs; ++i) trace.push_back(sim.state(i));
  }
  return trace;
}

bool bit_identical(const QuadState& a, const QuadState& b) {
  return std::memcmp(a.p_w.data(), b.p_w.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.v_w.data(), b.v_w.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.q_wb.coeffs().data(), b.q_wb.coeffs().data(), sizeof(double) * 4) == 0 &&
         std::memcmp(a.omega_b.data(), b.omega_b.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.motor_thrust_n.data(), b.motor_thrust_n.data(), sizeof(double) * 4) == 0;
}

TEST(BatchSim, DeterministicAcrossThreadCounts) {
  const auto one = run_random_batch(1, 5);
  const auto two = run_random_batch(2, 5);
  const auto again = run_random_batch(2, 5);
  const auto other = run_random_batch(1, 6);
  ASSERT_EQ(one.size(), two.size());
  for (size_t k = 0; k < one.size(); ++k) {
    ASSERT_TRUE(bit_identical(one[k], two[k])) << "record " << k;
    ASSERT_TRUE(bit_identical(two[k], again[k])) << "record " << k;
  }
  EXPECT_FALSE(bit_identical(one.back(), other.back()));
}

TEST(BatchSim, PhysicsTerminationsFreezeTheEnv) {
  QuadParams p = gear_fpv();
  QuadParams spinny = p;
  spinny.termination.omega_sanity_rad_s = 5.0;
  BatchSim sim(4, 2, p);
  QuadState low = hover_state(p, {0, 0, 0.5});
  low.motor_thrust_n.setZero();
  sim.reset(0, p, low);                                   // falls: crash_low
  sim.reset(1, spinny, hover_state(p, {0, 0, 3}));        // spins: spin_out
  sim.reset(2, p, hover_state(p, {0, 0, 3}));             // NaN action: nan
  sim.reset(3, p, hover_state(p, {1, 1, 3}));             // hovers on
  Eigen::Matrix4Xd a = hover_actions(p, 4);
  a(0, 0) = 0.0;
  a(3, 1) = 15.0;
  a(1, 2) = std::nan("");
  for (int k = 0; k < 100; ++k) sim.step(a);
  EXPECT_EQ(sim.status(0), ExitStatus::crash_low);
  EXPECT_EQ(sim.status(1), ExitStatus::spin_out);
  EXPECT_EQ(sim.status(2), ExitStatus::nan);
  EXPECT_EQ(sim.status(3), ExitStatus::running);
  EXPECT_LT(sim.state(0).p_w.z(), p.termination.min_altitude_m);
  EXPECT_GT(sim.state(0).p_w.z(), 0.0);  // stopped right after crossing, not integrated on
  // not stepped any more
  const QuadState frozen = sim.state(0);
  sim.step(a);
  EXPECT_TRUE(bit_identical(frozen, sim.state(0)));
  // reset brings it back
  sim.reset(0, p, hover_state(p, {0, 0, 2}));
  EXPECT_EQ(sim.status(0), ExitStatus::running);
  sim.step(hover_actions(p, 4));
  EXPECT_EQ(sim.status(0), ExitStatus::running);
}

TEST(BatchSim, ParallelForCoversEveryEnvOnce) {
  BatchSim sim(101, 2, gear_fpv());
  EXPECT_EQ(sim.size(), 101);
  EXPECT_EQ(sim.threads(), 2);
  std::vector<std::atomic<int>> hits(101);
  for (int rep = 0; rep < 50; ++rep)
    sim.parallel_for([&](int b, int e) {
      for (int i = b; i < e; ++i) hits[i].fetch_add(1);
    });
  for (int i = 0; i < 101; ++i) EXPECT_EQ(hits[i].load(), 50) << i;
}

TEST(BatchSim, BadInputsAreRejected) {
  BatchSim sim(3, 1, gear_fpv());
  EXPECT_THROW(sim.step(Eigen::Matrix4Xd::Zero(4, 2)), std::invalid_argument);
  QuadParams bad = gear_fpv();
  bad.dynamics.mass_kg = -1.0;
  EXPECT_THROW(sim.reset(0, bad, QuadState{}), std::invalid_argument);
  EXPECT_THROW(BatchSim(2, 1, bad), std::invalid_argument);
  QuadState s;
  s.p_w.x() = std::nan("");
  EXPECT_THROW(sim.reset(1, gear_fpv(), s), std::invalid_argument);
  EXPECT_THROW(sim.reset(3, gear_fpv(), QuadState{}), std::out_of_range);
  EXPECT_THROW(BatchSim(0, 1), std::invalid_argument);
}

TEST(BatchSim, ActionsAreClippedToTheirRanges) {
  const QuadParams p = gear_fpv();
  BatchSim sim(2, 1, p);
  sim.reset(0, p, hover_state(p, {0, 0, 3}));
  sim.reset(1, p, hover_state(p, {0, 0, 3}));
  Eigen::Matrix4Xd a(4, 2);
  a.col(0) << 1000.0, 0, 0, 1000.0;  // clipped to f_max and 20 rad/s
  a.col(1) << p.f_max_total_n(), 0, 0, p.control.omega_cmd_max_rad_s;
  for (int k = 0; k < 20; ++k) sim.step(a);
  EXPECT_TRUE(bit_identical(sim.state(0), sim.state(1)));
}

}  // namespace
}  // namespace gear::physics
