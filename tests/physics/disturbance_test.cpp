// Tests of physics/disturbance.cpp and the wind/latency path of physics/batch_sim.cpp: the
// gust processes' mean, variance and correlation against their closed forms, the steady
// drift of a drone in a constant wind, and action/observation delays as exact shifts.
#include "physics/disturbance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "physics/batch_sim.h"

namespace gear::physics {
namespace {

// samples of one gust axis (world frame) at dt
std::vector<double> gust_series(const WindSpec& w, int axis, int n, double dt = 1e-3) {
  GustProcess g(w, dt);
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = g.step()[axis];
  return x;
}

struct Stats {
  double mean, var;
};
Stats stats(const std::vector<double>& x) {
  double m = 0, v = 0;
  for (double a : x) m += a;
  m /= x.size();
  for (double a : x) v += (a - m) * (a - m);
  return {m, v / x.size()};
}
// normalised autocorrelation at a lag of k samples
double autocorr(const std::vector<double>& x, int k) {
  const Stats s = stats(x);
  double c = 0;
  for (size_t i = 0; i + k < x.size(); ++i) c += (x[i] - s.mean) * (x[i + k] - s.mean);
  return c / (x.size() - k) / s.var;
}

// OU: R(t) = σ² exp(-t/τ). 2000 s of 1 ms samples = 4000 correlation times: the sampling
// error of the mean is σ·sqrt(2τ/T) ≈ 0.034, of the variance ≈ 2.2 %, of ρ ≈ 0.02.
TEST(Gusts, OrnsteinUhlenbeckMatchesItsClosedForm) {
  WindSpec w;
  w.gusts = GustModel::ou;
  w.sigma_m_s = 1.5;
  w.tau_s = 0.5;
  w.seed = 11;
  for (int axis = 0; axis < 3; ++axis) {
    const auto x = gust_series(w, axis, 2'000'000);
    const Stats s = stats(x);
    EXPECT_NEAR(s.mean, 0.0, 4 * 1.5 * std::sqrt(2 * 0.5 / 2000));
    EXPECT_NEAR(s.var, 1.5 * 1.5, 0.1 * 1.5 * 1.5);
    EXPECT_NEAR(autocorr(x, 500), std::exp(-1.0), 0.05);    // lag τ
    EXPECT_NEAR(autocorr(x, 1000), std::exp(-2.0), 0.05);   // lag 2τ
    EXPECT_NEAR(autocorr(x, 1), std::exp(-1e-3 / 0.5), 1e-3);
  }
}

// Dryden, wind along world y at 5 m/s, L = 10 m: T = L/V = 2 s. Longitudinal (world y)
// exp(-t/T); lateral (world x) and vertical (1 - t/(2T)) exp(-t/T), zero at t = 2T.
TEST(Gusts, DrydenMatchesItsClosedForm) {
  WindSpec w;
  w.gusts = GustModel::dryden;
  w.mean_w = Eigen::Vector3d(0, 5, 0);
  w.sigma_m_s = 1.0;
  w.length_m = 10.0;
  w.seed = 5;
  const int n = 4'000'000, lag_T = 2000;
  const auto u = gust_series(w, 1, n);
  const Stats su = stats(u);
  EXPECT_NEAR(su.mean, 0.0, 0.1);
  EXPECT_NEAR(su.var, 1.0, 0.15);
  EXPECT_NEAR(autocorr(u, lag_T), std::exp(-1.0), 0.06);
  for (int axis : {0, 2}) {
    const auto v = gust_series(w, axis, n);
    const Stats sv = stats(v);
    EXPECT_NEAR(sv.mean, 0.0, 0.1) << axis;
    EXPECT_NEAR(sv.var, 1.0, 0.15) << axis;
    EXPECT_NEAR(autocorr(v, lag_T), 0.5 * std::exp(-1.0), 0.06) << axis;
    EXPECT_NEAR(autocorr(v, 2 * lag_T), 0.0, 0.06) << axis;
    EXPECT_NEAR(autocorr(v, lag_T / 4), (1 - 0.125) * std::exp(-0.25), 0.06) << axis;
  }
  // the longitudinal axis really is along the wind: world x is lateral, not exp(-t/T)
  EXPECT_LT(autocorr(gust_series(w, 0, n), 2 * lag_T), std::exp(-2.0) - 0.06);
}

TEST(Gusts, SameSeedSameGusts) {
  WindSpec w;
  w.gusts = GustModel::dryden;
  w.sigma_m_s = 2;
  w.length_m = 30;
  w.seed = 99;
  EXPECT_EQ(gust_series(w, 2, 1000), gust_series(w, 2, 1000));
  WindSpec v = w;
  v.seed = 100;
  EXPECT_NE(gust_series(w, 2, 1000), gust_series(v, 2, 1000));
}

QuadState level_hover(const QuadParams& p) {
  QuadState s;
  s.p_w = Eigen::Vector3d(0, 0, 50);
  s.motor_thrust_n.setConstant(p.hover_thrust_n() / 4);
  return s;
}

// level, hover thrust, zero rate command, constant wind W along x: the only horizontal
// force is the drag on the air-relative velocity, K (W - v), so v_x(t) = W (1 - exp(-K t/m))
TEST(Wind, ConstantWindGivesTheExpectedDrift) {
  const QuadParams p = gear_fpv();
  BatchSim sim(2, 1, p);
  Disturbance d;
  d.wind.mean_w = Eigen::Vector3d(3.0, 0, 0);
  sim.reset(0, p, level_hover(p), d);
  sim.reset(1, p, level_hover(p));  // no wind
  Eigen::Matrix4Xd a = Eigen::Matrix4Xd::Zero(4, 2);
  a.row(0).setConstant(p.hover_thrust_n());
  const double k_m = p.dynamics.drag_n_s_per_m.x() / p.dynamics.mass_kg;
  for (int step = 1; step <= 300; ++step) {
    sim.step(a);
    const double t = step * p.control.policy_dt_s;
    if (step == 1 || step == 100 || step == 300) {  // step 1: ≈ the drift force K W / m × t
      const double expect = 3.0 * (1 - std::exp(-k_m * t));
      EXPECT_NEAR(sim.state(0).v_w.x(), expect, 2e-3 * expect + 1e-5) << "t = " << t;
      EXPECT_NEAR(sim.state(0).v_w.y(), 0.0, 1e-5);
      EXPECT_NEAR(sim.state(1).v_w.x(), 0.0, 1e-5);
    }
  }
  EXPECT_EQ(sim.status(0), ExitStatus::running);
}

// a latency of k policy steps shifts the applied command sequence by exactly k steps
TEST(Latency, ActionDelayShiftsTheAppliedSequence) {
  const QuadParams p = gear_fpv();
  const int S = p.control.substeps;
  for (int k : {0, 1, 3}) {
    BatchSim sim(1, 1, p);
    Disturbance d;
    d.action_delay_substeps = k * S;
    sim.reset(0, p, level_hover(p), d);
    const Eigen::Vector4d reset_cmd = sim.applied_command(0);
    std::vector<Eigen::Vector4d> given, applied;
    for (int n = 0; n < 20; ++n) {
      Eigen::Vector4d a(p.hover_thrust_n() * (1 + 0.01 * n), 0.1 * n, -0.05 * n, 0.02 * n);
      given.push_back(a);
      sim.step(a);
      applied.push_back(sim.applied_command(0));
    }
    for (int n = 0; n < 20; ++n) {
      const Eigen::Vector4d want = n >= k ? given[n - k] : reset_cmd;
      EXPECT_EQ(applied[n], want) << "k = " << k << ", step " << n;
    }
  }
}

// a delay that is not a whole policy step takes effect part-way through a step
TEST(Latency, SubstepDelayLiesBetweenWholeSteps) {
  const QuadParams p = gear_fpv();
  auto z_after = [&](int delay) {
    BatchSim sim(1, 1, p);
    Disturbance d;
    d.action_delay_substeps = delay;
    sim.reset(0, p, level_hover(p), d);
    Eigen::Vector4d a(1.5 * p.hover_thrust_n(), 0, 0, 0);
    for (int n = 0; n < 5; ++n) sim.step(a);
    return sim.state(0).p_w.z();
  };
  const double z0 = z_after(0), z5 = z_after(5), z10 = z_after(10);
  EXPECT_GT(z0, z5);
  EXPECT_GT(z5, z10);
}

// the observed state is the present one of k policy steps ago
TEST(Latency, ObservationDelayReturnsTheOlderState) {
  const QuadParams p = gear_fpv();
  BatchSim sim(1, 1, p);
  Disturbance d;
  d.observation_delay_substeps = 2 * p.control.substeps;
  const QuadState s0 = level_hover(p);
  sim.reset(0, p, s0, d);
  std::vector<QuadState> truth{sim.state(0)};
  for (int n = 1; n <= 10; ++n) {
    sim.step(Eigen::Vector4d(1.3 * p.hover_thrust_n(), 0.5, 0, 0));
    truth.push_back(sim.state(0));
    const QuadState& o = sim.observed_state(0);
    const QuadState& want = truth[std::max(0, n - 2)];
    EXPECT_EQ(o.p_w, want.p_w) << n;
    EXPECT_EQ(o.v_w, want.v_w) << n;
    EXPECT_EQ(o.q_wb.coeffs(), want.q_wb.coeffs()) << n;
    EXPECT_EQ(o.omega_b, want.omega_b) << n;
    EXPECT_EQ(o.motor_thrust_n, want.motor_thrust_n) << n;
  }
  EXPECT_NE(sim.observed_state(0).p_w, sim.state(0).p_w);
}

// the truth at substep resolution: the same drone with a 1 ms policy step, so that every
// substep's state is a read-out; cmd(t) gives the command applied over substep t
std::vector<QuadState> substep_truth(const QuadParams& p10, int n_substeps,
                                     const std::function<Eigen::Vector4d(int)>& cmd) {
  QuadParams p1 = p10;
  p1.control.policy_dt_s = p10.control.policy_dt_s / p10.control.substeps;
  p1.control.substeps = 1;
  BatchSim sim(1, 1, p1);
  sim.reset(0, p1, level_hover(p10));
  std::vector<QuadState> out{sim.state(0)};
  for (int t = 0; t < n_substeps; ++t) {
    sim.step(cmd(t));
    out.push_back(sim.state(0));
  }
  return out;
}

Eigen::Vector4d command_at(const QuadParams& p, int n) {  // policy step n's command
  return Eigen::Vector4d(p.hover_thrust_n() * (1.1 + 0.02 * (n % 5)), 0.4 * std::sin(n), 0.3, -0.2);
}

// a delay of d substeps that is not a whole policy step (d = 3, 13 with S = 10): exactly the
// substep-resolution truth, for the applied command and for the observed state
TEST(Latency, SubstepDelaysMatchTheSubstepTruth) {
  const QuadParams p = gear_fpv();
  const int S = p.control.substeps, steps = 8;
  for (int d : {3, 13}) {
    // action delay: over substep t the command of step floor((t - d) / S), the reset one before
    const auto truth = substep_truth(p, steps * S, [&](int t) {
      return t - d < 0 ? Eigen::Vector4d(p.hover_thrust_n(), 0, 0, 0) : command_at(p, (t - d) / S);
    });
    BatchSim sim(1, 1, p);
    Disturbance dl;
    dl.action_delay_substeps = d;
    sim.reset(0, p, level_hover(p), dl);
    for (int n = 0; n < steps; ++n) {
      sim.step(command_at(p, n));
      EXPECT_EQ(sim.state(0).p_w, truth[(n + 1) * S].p_w) << "d = " << d << ", step " << n;
      EXPECT_EQ(sim.state(0).omega_b, truth[(n + 1) * S].omega_b) << "d = " << d << ", step " << n;
    }
    // observation delay: at the end of step k the state of substep k S - d
    const auto plain = substep_truth(p, steps * S, [&](int t) { return command_at(p, t / S); });
    BatchSim obs(1, 1, p);
    Disturbance od;
    od.observation_delay_substeps = d;
    obs.reset(0, p, level_hover(p), od);
    for (int n = 0; n < steps; ++n) {
      obs.step(command_at(p, n));
      const int t = std::max(0, (n + 1) * S - d);
      EXPECT_EQ(obs.observed_state(0).p_w, plain[t].p_w) << "d = " << d << ", step " << n;
      EXPECT_EQ(obs.observed_state(0).v_w, plain[t].v_w) << "d = " << d << ", step " << n;
      EXPECT_EQ(obs.observed_state(0).motor_thrust_n, plain[t].motor_thrust_n) << "d = " << d;
      EXPECT_EQ(obs.state(0).p_w, plain[(n + 1) * S].p_w);
    }
  }
}

TEST(Latency, DelayOutsideTheHistoryIsRefused) {
  const QuadParams p = gear_fpv();
  BatchSim sim(1, 1, p);
  Disturbance d;
  d.action_delay_substeps = -1;
  EXPECT_THROW(sim.reset(0, p, level_hover(p), d), std::invalid_argument);
  d.action_delay_substeps = kMaxDelaySubsteps + 1;
  EXPECT_THROW(sim.reset(0, p, level_hover(p), d), std::invalid_argument);
}

}  // namespace
}  // namespace gear::physics
