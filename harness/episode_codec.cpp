// Episode results ↔ bytes (see episode_codec.h): fixed-width little fields in order.
#include "harness/episode_codec.h"

#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace gear::harness {
namespace {

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    s_.append(p, sizeof v);
  }
  template <class M>
  void put_all(const M& m) {
    for (int i = 0; i < m.size(); ++i) put(static_cast<double>(m.data()[i]));
  }
  std::string s_;
};

class Reader {
 public:
  explicit Reader(const std::string& s) : s_(s) {}
  template <class T>
  T get() {
    if (pos_ + sizeof(T) > s_.size()) throw std::runtime_error("episode bytes: truncated");
    T v;
    std::memcpy(&v, s_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  template <class M>
  void get_all(M& m) {
    for (int i = 0; i < m.size(); ++i) m.data()[i] = get<double>();
  }
  bool done() const { return pos_ == s_.size(); }

 private:
  const std::string& s_;
  size_t pos_ = 0;
};

}  // namespace

std::string encode_episodes(const std::vector<EpisodeResult>& eps) {
  Writer w;
  w.put(static_cast<std::int64_t>(eps.size()));
  for (const auto& e : eps) {
    w.put(static_cast<std::int32_t>(e.index));
    w.put(static_cast<std::int32_t>(e.cmd.task));
    w.put(e.cmd.scalar);
    w.put(static_cast<std::uint8_t>(e.in_distribution));
    w.put(static_cast<std::uint8_t>(e.success));
    w.put(static_cast<std::int32_t>(e.exit));
    w.put(e.error);
    w.put(e.ret);
    w.put(static_cast<std::int32_t>(e.steps));
    const EpisodeConditions& c = e.conditions;
    for (double x : {c.mass, c.inertia, c.motor_f_max, c.motor_tau, c.drag, c.wind_speed_m_s,
                     c.gust_sigma_m_s, c.action_delay_ms, c.observation_delay_ms, c.bias_p_m,
                     c.bias_v_m_s, c.bias_omega_rad_s})
      w.put(x);
    w.put(static_cast<std::int64_t>(e.trajectory.size()));
    for (const auto& t : e.trajectory) {
      w.put(t.t_s);
      w.put_all(t.p_w);
      w.put_all(t.v_w);
      w.put_all(t.p_des_w);
      w.put_all(t.q_wb.coeffs());
      w.put_all(t.omega_b);
      w.put_all(t.omega_des_b);
      w.put_all(t.motor_thrust_n);
      w.put_all(t.action);
    }
  }
  return w.s_;
}

void decode_episodes(const std::string& bytes, std::vector<EpisodeResult>& out) {
  Reader r(bytes);
  const auto n = r.get<std::int64_t>();
  if (n < 0 || n > static_cast<std::int64_t>(bytes.size())) throw std::runtime_error("episode bytes: bad count");
  for (std::int64_t k = 0; k < n; ++k) {
    EpisodeResult e;
    e.index = r.get<std::int32_t>();
    e.cmd.task = static_cast<Task>(r.get<std::int32_t>());
    e.cmd.scalar = r.get<double>();
    e.in_distribution = r.get<std::uint8_t>() != 0;
    e.success = r.get<std::uint8_t>() != 0;
    e.exit = static_cast<ExitStatus>(r.get<std::int32_t>());
    e.error = r.get<double>();
    e.ret = r.get<double>();
    e.steps = r.get<std::int32_t>();
    EpisodeConditions& c = e.conditions;
    for (double* x : {&c.mass, &c.inertia, &c.motor_f_max, &c.motor_tau, &c.drag, &c.wind_speed_m_s,
                      &c.gust_sigma_m_s, &c.action_delay_ms, &c.observation_delay_ms, &c.bias_p_m,
                      &c.bias_v_m_s, &c.bias_omega_rad_s})
      *x = r.get<double>();
    const auto m = r.get<std::int64_t>();
    if (m < 0 || m > static_cast<std::int64_t>(bytes.size())) throw std::runtime_error("episode bytes: bad trajectory");
    e.trajectory.resize(static_cast<size_t>(m));
    for (auto& t : e.trajectory) {
      t.t_s = r.get<double>();
      r.get_all(t.p_w);
      r.get_all(t.v_w);
      r.get_all(t.p_des_w);
      r.get_all(t.q_wb.coeffs());
      r.get_all(t.omega_b);
      r.get_all(t.omega_des_b);
      r.get_all(t.motor_thrust_n);
      r.get_all(t.action);
    }
    out.push_back(std::move(e));
  }
  if (!r.done()) throw std::runtime_error("episode bytes: trailing data");
}

}  // namespace gear::harness
