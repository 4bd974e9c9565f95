// Batched quadrotor simulator (see batch_sim.h). Per policy step and env, substeps times:
// rate controller -> mixer -> motor lag -> force/torque on the Bullet body -> Bullet step.
// Threads: worker 0 is the calling thread, workers 1..T-1 are persistent threads woken by
// a generation counter (brief spin, then a futex wait, so idle workers burn no CPU).
#include "physics/batch_sim.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

#include "physics/bullet_world.h"
#include "physics/mixer.h"
#include "physics/motor_lag.h"
#include "physics/rate_controller.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define GEAR_CPU_RELAX() _mm_pause()
#else
#define GEAR_CPU_RELAX() std::this_thread::yield()
#endif

namespace gear::physics {

namespace {

// wait for an atomic to leave `seen`: spin ~20 µs (a policy step of the harness is ~ms, so a
// short spin catches back-to-back steps), then sleep on the futex so idle workers burn no CPU
template <class T>
T await_change(const std::atomic<T>& a, T seen) {
  T v = a.load(std::memory_order_acquire);
  if (v != seen) return v;
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(20);
  for (int k = 1; v == seen; ++k) {
    GEAR_CPU_RELAX();
    v = a.load(std::memory_order_acquire);
    if ((k & 63) == 0 && std::chrono::steady_clock::now() > until) break;
  }
  while (v == seen) {
    a.wait(seen, std::memory_order_acquire);
    v = a.load(std::memory_order_acquire);
  }
  return v;
}

// everything the inner loop needs for one env, precomputed at reset()
struct Env {
  RateController rate;
  Mixer mixer;
  MotorLag lag;
  Eigen::Vector3d drag = Eigen::Vector3d::Zero();  // K_drag (N·s/m)
  Eigen::Vector4d motor_n = Eigen::Vector4d::Zero();
  double f_sum_cmd_n = 0.0;
  Eigen::Vector3d omega_cmd_b = Eigen::Vector3d::Zero();
  ExitStatus status = ExitStatus::running;
  // disturbance (physics/disturbance.h); off unless reset() was given one
  bool wind_on = false;
  GustProcess gust;
  int act_delay = 0, obs_delay = 0;  // substeps
  long long substep = 0;             // substeps since reset
  long long policy_step = 0;         // step() calls since reset
  Eigen::Vector4d reset_cmd = Eigen::Vector4d::Zero();
  std::vector<Eigen::Vector4d> cmd_ring;  // clipped commands of the last policy steps
  // the state at substep k S - obs_delay, for the observation at the end of policy step k
  // (one kept per policy step: only those are ever observed)
  std::vector<QuadState> state_ring;
  QuadState reset_state, observed;
};

ExitStatus physics_status(const QuadState& s, const Termination& t) {
  const bool finite = s.p_w.allFinite() && s.v_w.allFinite() && s.q_wb.coeffs().allFinite() &&
                      s.omega_b.allFinite() && s.motor_thrust_n.allFinite();
  if (!finite) return ExitStatus::nan;
  if (s.omega_b.norm() > t.omega_sanity_rad_s) return ExitStatus::spin_out;
  if (s.p_w.z() < t.min_altitude_m) return ExitStatus::crash_low;
  return ExitStatus::running;
}

}  // namespace

struct BatchSim::Impl {
  int n = 0;
  int n_threads = 1;
  std::vector<int> begin;  // range of worker w: [begin[w], begin[w + 1])
  std::vector<std::unique_ptr<BulletWorld>> worlds;
  std::vector<Env> envs;
  std::vector<QuadParams> params;
  std::vector<QuadState> states;
  const Eigen::Ref<const Eigen::Matrix4Xd>* actions = nullptr;  // valid during step()

  // thread pool
  std::vector<std::thread> threads;
  std::atomic<std::uint64_t> generation{0};
  std::atomic<int> pending{0};
  std::atomic<bool> stop{false};
  const std::function<void(int, int)>* job = nullptr;

  int world_of(int i) const {
    return static_cast<int>(std::upper_bound(begin.begin(), begin.end(), i) - begin.begin()) - 1;
  }

  void worker_loop(int w) {
    std::uint64_t seen = 0;
    for (;;) {
      seen = await_change(generation, seen);
      if (stop.load(std::memory_order_acquire)) return;
      (*job)(begin[w], begin[w + 1]);
      if (pending.fetch_sub(1, std::memory_order_acq_rel) == 1) pending.notify_one();
    }
  }

  // runs fn over every worker's range; the caller takes worker 0
  void run(const std::function<void(int, int)>& fn) {
    if (n_threads > 1) {
      job = &fn;
      pending.store(n_threads - 1, std::memory_order_relaxed);
      generation.fetch_add(1, std::memory_order_release);
      generation.notify_all();
    }
    fn(begin[0], begin[1]);
    if (n_threads > 1) {
      for (int left = pending.load(std::memory_order_acquire); left != 0;)
        left = await_change(pending, left);
    }
  }

  void step_range(int b, int e);
  void read_state(int i);
};

void BatchSim::Impl::read_state(int i) {
  const int w = world_of(i);
  QuadState& s = states[i];
  worlds[w]->get_state(i - begin[w], s.p_w, s.v_w, s.q_wb, s.omega_b);
  s.motor_thrust_n = envs[i].motor_n;
}

void BatchSim::Impl::step_range(int b, int e) {
  if (b >= e) return;
  const int w = world_of(b);
  BulletWorld& world = *worlds[w];
  const int off = begin[w];

  // latch the (clipped) action of every running env
  for (int i = b; i < e; ++i) {
    Env& env = envs[i];
    if (env.status != ExitStatus::running) continue;
    const auto a = actions->col(i);
    if (!a.allFinite()) {  // a non-finite action is a non-finite state one step later
      env.status = ExitStatus::nan;
      world.set_enabled(i - off, false);
      continue;
    }
    const Control& c = params[i].control;
    const double f = std::clamp(a[0], 0.0, params[i].f_max_total_n());
    const Eigen::Vector3d w = a.tail<3>().cwiseMax(-c.omega_cmd_max_rad_s).cwiseMin(c.omega_cmd_max_rad_s);
    if (env.act_delay == 0) {
      env.f_sum_cmd_n = f;
      env.omega_cmd_b = w;
    } else {
      env.cmd_ring[env.policy_step % env.cmd_ring.size()] << f, w;
    }
    ++env.policy_step;
  }

  const int substeps = params[b].control.substeps;
  const double dt = params[b].control.policy_dt_s / substeps;
  for (int k = 0; k < substeps; ++k) {
    for (int i = b; i < e; ++i) {
      Env& env = envs[i];
      if (env.status != ExitStatus::running) continue;
      if (env.act_delay > 0) {  // the command given floor((t - d) / S) policy steps ago
        const long long src = env.substep - env.act_delay;
        const Eigen::Vector4d& cmd =
            src < 0 ? env.reset_cmd : env.cmd_ring[(src / substeps) % env.cmd_ring.size()];
        env.f_sum_cmd_n = cmd[0];
        env.omega_cmd_b = cmd.tail<3>();
      }
      ++env.substep;
      BodyFrame f;
      world.read(i - off, f);
      Eigen::Matrix3d R_wb;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R_wb(r, c) = f.R_wb[3 * r + c];
      const Eigen::Vector3d v_w(f.v_w[0], f.v_w[1], f.v_w[2]);
      const Eigen::Vector3d omega_b =
          R_wb.transpose() * Eigen::Vector3d(f.omega_w[0], f.omega_w[1], f.omega_w[2]);

      // rate loop -> mixer -> motor lag (thrust reached at the end of this substep)
      const Eigen::Vector3d tau_cmd_b = env.rate.update(env.omega_cmd_b, omega_b);
      const Eigen::Vector4d f_cmd_n = env.mixer.mix(env.f_sum_cmd_n, tau_cmd_b);
      env.motor_n = env.lag.step(env.motor_n, f_cmd_n);

      // thrust along body z, linear drag on the air-relative velocity, motor torques
      const Eigen::Vector3d v_air = env.wind_on ? Eigen::Vector3d(v_w - env.gust.wind_step()) : v_w;
      const Eigen::Vector3d force_w =
          R_wb.col(2) * env.motor_n.sum() - env.drag.cwiseProduct(v_air);
      const Eigen::Vector3d torque_w = R_wb * env.mixer.torque_b(env.motor_n);
      const float fw[3] = {static_cast<float>(force_w.x()), static_cast<float>(force_w.y()),
                           static_cast<float>(force_w.z())};
      const float tw[3] = {static_cast<float>(torque_w.x()), static_cast<float>(torque_w.y()),
                           static_cast<float>(torque_w.z())};
      world.apply(i - off, fw, tw);
    }
    world.step(dt);
    for (int i = b; i < e; ++i) {  // history for a delayed observation
      Env& env = envs[i];
      if (env.obs_delay == 0 || env.status != ExitStatus::running) continue;
      if ((env.substep + env.obs_delay) % substeps != 0) continue;
      const long long k = (env.substep + env.obs_delay) / substeps;
      QuadState& s = env.state_ring[k % env.state_ring.size()];
      world.get_state(i - off, s.p_w, s.v_w, s.q_wb, s.omega_b);
      s.motor_thrust_n = env.motor_n;
    }
  }

  // read-out and physics terminations; terminated envs leave the world until reset
  for (int i = b; i < e; ++i) {
    Env& env = envs[i];
    if (env.status != ExitStatus::running) continue;
    read_state(i);
    if (env.obs_delay > 0) {
      const long long k = env.substep / substeps;  // this policy step's number, from 1
      env.observed = env.substep - env.obs_delay <= 0 ? env.reset_state
                                                      : env.state_ring[k % env.state_ring.size()];
    }
    env.status = physics_status(states[i], params[i].termination);
    if (env.status != ExitStatus::running) world.set_enabled(i - off, false);
  }
}

BatchSim::BatchSim(int n_envs, int n_threads, const QuadParams& nominal)
    : impl_(std::make_unique<Impl>()) {
  if (n_envs < 1)
    throw std::invalid_argument("BatchSim: n_envs = " + std::to_string(n_envs) +
                                " (expected >= 1)");
  validate(nominal);
  Impl& m = *impl_;
  if (n_threads <= 0) n_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  m.n = n_envs;
  m.n_threads = std::min(n_threads, n_envs);
  for (int w = 0; w <= m.n_threads; ++w)
    m.begin.push_back(static_cast<int>(static_cast<long long>(n_envs) * w / m.n_threads));
  m.envs.resize(n_envs);
  m.params.assign(n_envs, nominal);
  m.states.resize(n_envs);
  for (int w = 0; w < m.n_threads; ++w) {
    m.worlds.push_back(std::make_unique<BulletWorld>(nominal.dynamics.gravity_m_s2));
    for (int i = m.begin[w]; i < m.begin[w + 1]; ++i)
      m.worlds[w]->add_body(nominal.dynamics.mass_kg, nominal.dynamics.inertia_kgm2);
  }
  QuadState s0;
  s0.motor_thrust_n.setConstant(nominal.hover_thrust_n() / 4.0);
  for (int i = 0; i < n_envs; ++i) reset(i, nominal, s0);
  for (int w = 1; w < m.n_threads; ++w) m.threads.emplace_back([this, w] { impl_->worker_loop(w); });
}

BatchSim::~BatchSim() {
  Impl& m = *impl_;
  m.stop.store(true, std::memory_order_release);
  m.generation.fetch_add(1, std::memory_order_release);
  m.generation.notify_all();
  for (auto& t : m.threads) t.join();
}

int BatchSim::size() const { return impl_->n; }
int BatchSim::threads() const { return impl_->n_threads; }

void BatchSim::reset(int i, const QuadParams& p, const QuadState& s0) { reset(i, p, s0, Disturbance{}); }

void BatchSim::reset(int i, const QuadParams& p, const QuadState& s0, const Disturbance& d) {
  Impl& m = *impl_;
  if (i < 0 || i >= m.n)
    throw std::out_of_range("BatchSim::reset: env " + std::to_string(i) + " of " +
                            std::to_string(m.n));
  validate(p);
  if (!(s0.p_w.allFinite() && s0.v_w.allFinite() && s0.q_wb.coeffs().allFinite() &&
        s0.omega_b.allFinite() && s0.motor_thrust_n.allFinite()) ||
      s0.q_wb.norm() < 1e-9)
    throw std::invalid_argument("BatchSim::reset: env " + std::to_string(i) +
                                ": initial state is not finite (or a zero quaternion)");
  const Control& c0 = m.params[m.begin[m.world_of(i)]].control;
  if (p.control.substeps != c0.substeps || p.control.policy_dt_s != c0.policy_dt_s)
    throw std::invalid_argument("BatchSim::reset: env " + std::to_string(i) +
                                ": control.policy_dt_s/substeps must match the batch");
  const double dt = p.control.substep_s();
  // everything that can throw before anything of env i changes
  for (int delay : {d.action_delay_substeps, d.observation_delay_substeps})
    if (delay < 0 || delay > kMaxDelaySubsteps)
      throw std::invalid_argument("BatchSim::reset: env " + std::to_string(i) + ": delay of " +
                                  std::to_string(delay) + " substeps outside [0, " +
                                  std::to_string(kMaxDelaySubsteps) + "]");
  GustProcess gust = d.wind.active() ? GustProcess(d.wind, dt) : GustProcess();
  m.params[i] = p;
  Env& env = m.envs[i];
  env.rate = RateController(p.rate, p.dynamics.inertia_kgm2, dt);
  env.mixer = Mixer(p.dynamics);
  env.lag = MotorLag(p.dynamics.motor_tau_s, dt);
  env.drag = p.dynamics.drag_n_s_per_m;
  env.motor_n = s0.motor_thrust_n.cwiseMax(0.0).cwiseMin(p.dynamics.motor_f_max_n);
  env.f_sum_cmd_n = env.motor_n.sum();
  env.omega_cmd_b.setZero();
  env.status = ExitStatus::running;
  env.wind_on = d.wind.active();
  env.gust = gust;
  env.act_delay = d.action_delay_substeps;
  env.obs_delay = d.observation_delay_substeps;
  env.substep = 0;
  env.policy_step = 0;
  env.reset_cmd << env.f_sum_cmd_n, 0, 0, 0;
  if (env.act_delay > 0) env.cmd_ring.assign(env.act_delay / p.control.substeps + 2, env.reset_cmd);
  if (env.obs_delay > 0) env.state_ring.resize(env.obs_delay / p.control.substeps + 2);

  const int w = m.world_of(i);
  BulletWorld& world = *m.worlds[w];
  const int b = i - m.begin[w];
  world.set_enabled(b, true);
  world.set_mass(b, p.dynamics.mass_kg, p.dynamics.inertia_kgm2);
  world.set_state(b, s0.p_w, s0.v_w, s0.q_wb, s0.omega_b);
  m.read_state(i);  // the float state Bullet actually holds
  env.reset_state = m.states[i];
  env.observed = m.states[i];
}

void BatchSim::step(const Eigen::Ref<const Eigen::Matrix4Xd>& actions) {
  Impl& m = *impl_;
  if (actions.cols() != m.n)
    throw std::invalid_argument("BatchSim::step: actions has " + std::to_string(actions.cols()) +
                                " columns, expected " + std::to_string(m.n));
  m.actions = &actions;
  const std::function<void(int, int)> fn = [&m](int b, int e) { m.step_range(b, e); };
  m.run(fn);
  m.actions = nullptr;
}

const QuadState& BatchSim::state(int i) const { return impl_->states.at(i); }
const QuadState& BatchSim::observed_state(int i) const {
  const Env& env = impl_->envs.at(i);
  return env.obs_delay > 0 ? env.observed : impl_->states[i];
}
Eigen::Vector4d BatchSim::applied_command(int i) const {
  const Env& env = impl_->envs.at(i);
  Eigen::Vector4d c;
  c << env.f_sum_cmd_n, env.omega_cmd_b;
  return c;
}
const QuadParams& BatchSim::params(int i) const { return impl_->params.at(i); }
ExitStatus BatchSim::status(int i) const { return impl_->envs.at(i).status; }

void BatchSim::parallel_for(const std::function<void(int begin, int end)>& fn) {
  impl_->run(fn);
}

}  // namespace gear::physics
