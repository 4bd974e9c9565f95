// Tests of harness/episode_codec.cpp: episodes with trajectories survive the round trip
// bit for bit; truncated or padded bytes are refused.
#include "harness/episode_codec.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gear::harness {
namespace {

std::vector<EpisodeResult> sample() {
  std::vector<EpisodeResult> v(3);
  for (int i = 0; i < 3; ++i) {
    auto& e = v[static_cast<size_t>(i)];
    e.index = 10 + i;
    e.cmd = {Task::roll, -1.0 / 3.0 + i};
    e.in_distribution = i != 1;
    e.success = i == 2;
    e.exit = i == 0 ? ExitStatus::crash_low : ExitStatus::success;
    e.error = std::nextafter(0.1, 1.0) * i;
    e.ret = -123.456 * i;
    e.steps = 200 + i;
    e.conditions = {1.0 + 0.01 * i, 0.9, 1.1, 2.0, 0.5, 3.25 * i, 0.75, 10.0 * i, 20.0};
  }
  TrajectorySample t;
  t.t_s = 0.01;
  t.p_w = {1, 2, 3};
  t.v_w = {-1, 0.5, 1e-300};
  t.p_des_w = {0, 0, 1};
  t.q_wb = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  t.omega_b = {3, 2, 1};
  t.omega_des_b = {0.1, 0.2, 0.3};
  t.motor_thrust_n = {1, 2, 3, 4};
  t.action = {-1, 0, 0.25, 1};
  v[1].trajectory = {t, t};
  v[1].trajectory[1].t_s = 0.02;
  return v;
}

TEST(EpisodeCodec, RoundTripIsExact) {
  const auto v = sample();
  std::vector<EpisodeResult> back;
  decode_episodes(encode_episodes(v), back);
  ASSERT_EQ(back.size(), v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(back[i].index, v[i].index);
    EXPECT_EQ(back[i].cmd.task, v[i].cmd.task);
    EXPECT_EQ(back[i].cmd.scalar, v[i].cmd.scalar);
    EXPECT_EQ(back[i].in_distribution, v[i].in_distribution);
    EXPECT_EQ(back[i].success, v[i].success);
    EXPECT_EQ(back[i].exit, v[i].exit);
    EXPECT_EQ(back[i].error, v[i].error);
    EXPECT_EQ(back[i].ret, v[i].ret);
    EXPECT_EQ(back[i].steps, v[i].steps);
    const EpisodeConditions &c = back[i].conditions, &d = v[i].conditions;
    EXPECT_EQ(c.mass, d.mass);
    EXPECT_EQ(c.inertia, d.inertia);
    EXPECT_EQ(c.motor_f_max, d.motor_f_max);
    EXPECT_EQ(c.motor_tau, d.motor_tau);
    EXPECT_EQ(c.drag, d.drag);
    EXPECT_EQ(c.wind_speed_m_s, d.wind_speed_m_s);
    EXPECT_EQ(c.gust_sigma_m_s, d.gust_sigma_m_s);
    EXPECT_EQ(c.action_delay_ms, d.action_delay_ms);
    EXPECT_EQ(c.observation_delay_ms, d.observation_delay_ms);
    ASSERT_EQ(back[i].trajectory.size(), v[i].trajectory.size());
    for (size_t k = 0; k < v[i].trajectory.size(); ++k) {
      const auto &a = back[i].trajectory[k], &b = v[i].trajectory[k];
      EXPECT_EQ(a.t_s, b.t_s);
      EXPECT_EQ(a.p_w, b.p_w);
      EXPECT_EQ(a.v_w, b.v_w);
      EXPECT_EQ(a.p_des_w, b.p_des_w);
      EXPECT_EQ(a.q_wb.coeffs(), b.q_wb.coeffs());
      EXPECT_EQ(a.omega_b, b.omega_b);
      EXPECT_EQ(a.omega_des_b, b.omega_des_b);
      EXPECT_EQ(a.motor_thrust_n, b.motor_thrust_n);
      EXPECT_EQ(a.action, b.action);
    }
  }
}

TEST(EpisodeCodec, RefusesTruncatedOrPaddedBytes) {
  const std::string b = encode_episodes(sample());
  std::vector<EpisodeResult> out;
  EXPECT_THROW(decode_episodes(b.substr(0, b.size() - 1), out), std::runtime_error);
  EXPECT_THROW(decode_episodes(b + "x", out), std::runtime_error);
  EXPECT_THROW(decode_episodes("", out), std::runtime_error);
}

}  // namespace
}  // namespace gear::harness
