// Episode runner (harness/runner.h): a batch of B slots over BatchSim; slot s runs
// episodes s, s + B, s + 2B, ... one after another. Episode i's draws come from
// Rng::stream(seed, i) only, and the policy sees its columns in whole panels (below), so
// results are the same, bit for bit, for any thread count. Per policy step: one physics
// step and one parallel region (task update, restarts, observation, policy, action
// mapping).
#include "harness/runner.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

#include "harness/env_core.h"
#include "harness/observation.h"
#include "physics/batch_sim.h"

namespace gear::harness {

namespace {

TrajectorySample sample_of(const EnvCore& core, const physics::QuadState& s, int step,
                           double dt) {
  TrajectorySample t;
  t.t_s = step * dt;
  t.p_w = s.p_w;
  t.v_w = s.v_w;
  t.q_wb = s.q_wb;
  t.omega_b = s.omega_b;
  t.motor_thrust_n = s.motor_thrust_n;
  const Reference ref = core.tracker().reference(s);
  t.p_des_w = ref.p_des_w;
  t.omega_des_b = ref.omega_des_b;
  t.action = core.action();
  return t;
}

// A network's matrix products and vectorised activations give a column the same
// arithmetic only when the column count is a multiple of the SIMD panel (Eigen's GEMM
// computes a tail of fewer than 4–8 columns, and elementwise ops a tail of fewer than 8
// values, with other instructions). A worker's column range starts and ends wherever the
// thread split falls, so the policy gets whole panels: the range's multiple of kPanel at
// once, and its tail padded to one panel with copies of its last column.
// A policy with memory (Policy::memory_dim) gets its columns of mem alongside; the padded
// columns' memory is a scratch copy.
constexpr int kPanel = 8, kMaxMemory = 16;
void act_in_panels(const Policy& policy, const Eigen::Ref<const Eigen::MatrixXf>& o,
                   Eigen::Ref<Eigen::MatrixXf> mem, Eigen::Ref<Eigen::MatrixXf> a) {
  const bool with_memory = mem.rows() > 0;
  auto act = [&](const auto& obs, auto&& memory, auto&& action) {
    if (with_memory)
      policy.act_with_memory(obs, memory, action);
    else
      policy.act(obs, action);
  };
  const Eigen::Index n = o.cols(), full = n / kPanel * kPanel;
  if (full > 0) act(o.leftCols(full), mem.leftCols(full), a.leftCols(full));
  if (full == n) return;
  const Eigen::Index r = n - full;
  Eigen::Matrix<float, obs::kActorDim, kPanel> po;
  Eigen::Matrix<float, obs::kActionDim, kPanel> pa;
  // on the stack: the tail runs every step (Policy memory is a few numbers per env)
  Eigen::Matrix<float, Eigen::Dynamic, kPanel, 0, kMaxMemory, kPanel> pm(mem.rows(), kPanel);
  po.leftCols(r) = o.rightCols(r);
  if (with_memory) pm.leftCols(r) = mem.rightCols(r);
  for (Eigen::Index j = r; j < kPanel; ++j) {
    po.col(j) = o.col(n - 1);
    if (with_memory) pm.col(j) = mem.col(n - 1);
  }
  act(po, pm, pa);
  a.rightCols(r) = pa.leftCols(r);
  if (with_memory) mem.rightCols(r) = pm.leftCols(r);
}

EpisodeConditions conditions_of(const EpisodeSpec& spec, const physics::QuadParams& nominal) {
  const physics::Dynamics &d = spec.params.dynamics, &n = nominal.dynamics;
  EpisodeConditions c;
  c.mass = d.mass_kg / n.mass_kg;
  c.inertia = d.inertia_kgm2.cwiseQuotient(n.inertia_kgm2).mean();
  c.motor_f_max = d.motor_f_max_n / n.motor_f_max_n;
  c.motor_tau = d.motor_tau_s / n.motor_tau_s;
  c.drag = d.drag_n_s_per_m.x() / n.drag_n_s_per_m.x();
  const physics::Disturbance& w = spec.disturbance;
  c.wind_speed_m_s = w.wind.mean_w.norm();
  c.gust_sigma_m_s = w.wind.gusts == physics::GustModel::none ? 0.0 : w.wind.sigma_m_s;
  const double step_ms = 1000.0 * nominal.control.substep_s();
  c.action_delay_ms = w.action_delay_substeps * step_ms;
  c.observation_delay_ms = w.observation_delay_substeps * step_ms;
  c.bias_p_m = spec.obs_bias.segment<3>(0).norm();
  c.bias_v_m_s = spec.obs_bias.segment<3>(3).norm();
  c.bias_omega_rad_s = spec.obs_bias.segment<3>(6).norm();
  return c;
}

}  // namespace

RunResult run_scenario(const Scenario& sc, const Policy& policy, const RunOptions& opt) {
  const int n_all = opt.episodes < 0 ? sc.episodes : opt.episodes;
  if (opt.batch < 1)
    throw std::invalid_argument("run_scenario: batch must be >= 1, got " +
                                std::to_string(opt.batch));
  if (opt.first < 0 || opt.first > n_all || (opt.count >= 0 && opt.first + opt.count > n_all))
    throw std::invalid_argument("run_scenario: episode block outside [0, " + std::to_string(n_all) + ")");
  // episodes are numbered globally; slot arithmetic below is local to the block
  const int first = static_cast<int>(opt.first);
  const int n_eps = static_cast<int>(opt.count < 0 ? n_all - opt.first : opt.count);
  if (n_eps == 0) return {};
  const auto t0 = std::chrono::steady_clock::now();
  const physics::QuadParams nominal = physics::preset(sc.preset);
  const double dt = nominal.control.policy_dt_s;
  const int B = std::min(opt.batch, n_eps);
  physics::BatchSim sim(B, opt.threads, nominal);
  const ObservationNoise* noise = sc.observation_noise ? &sc.noise : nullptr;

  RunResult res;
  res.episodes.resize(n_eps);
  std::vector<EnvCore> cores(B);
  // slot s runs episodes s, s + B, s + 2B, ...: a fixed assignment, so slots can start
  // their next episode inside the parallel region; -1: no episodes left
  std::vector<int> episode_of(B, -1);
  std::vector<long long> slot_steps(B, 0);
  Eigen::MatrixXf obs_m = Eigen::MatrixXf::Zero(obs::kActorDim, B);
  Eigen::MatrixXf act_m = Eigen::MatrixXf::Zero(obs::kActionDim, B);
  if (policy.memory_dim() > kMaxMemory)
    throw std::invalid_argument("run_scenario: policy memory of " + std::to_string(policy.memory_dim()) +
                                " numbers per env (at most " + std::to_string(kMaxMemory) + ")");
  Eigen::MatrixXf mem_m = Eigen::MatrixXf::Zero(policy.memory_dim(), B);  // policy memory
  Eigen::Matrix4Xd phys = Eigen::Matrix4Xd::Zero(4, B);

  auto start = [&](int slot, int i) {
    Rng rng = Rng::stream(sc.seed, static_cast<std::uint64_t>(first + i));
    const EpisodeSpec spec = draw_episode(sc, nominal, rng);
    sim.reset(slot, spec.params, spec.start, spec.disturbance);
    cores[slot].begin(spec, rng, dt);
    mem_m.col(slot).setZero();
    episode_of[slot] = i;
    EpisodeResult& r = res.episodes[i];
    r.index = first + i;
    r.cmd = spec.cmd;
    r.in_distribution = in_distribution(sc, spec.cmd.scalar);
    r.conditions = conditions_of(spec, nominal);
    if (first + i < opt.record_trajectories) r.trajectory.reserve(cores[slot].horizon_steps() + 1);
  };
  // observe, act on this worker's columns, map to physical actions
  auto observe_act = [&](int b, int e) {
    for (int s = b; s < e; ++s)
      if (episode_of[s] >= 0)
        cores[s].observe(sim.observed_state(s), nominal, noise, obs_m.col(s).data(), nullptr);
    act_in_panels(policy, obs_m.middleCols(b, e - b), mem_m.middleCols(b, e - b),
                  act_m.middleCols(b, e - b));
    for (int s = b; s < e; ++s) {
      if (episode_of[s] < 0) {
        phys.col(s).setZero();  // idle slot: falls out of the simulation
        continue;
      }
      cores[s].set_action(act_m.col(s).cast<double>());
      phys.col(s) = physical_action(cores[s].action(), sim.params(s));
      const int i = episode_of[s];
      if (first + i < opt.record_trajectories)
        res.episodes[i].trajectory.push_back(
            sample_of(cores[s], sim.state(s), cores[s].steps(), dt));
    }
  };

  sim.parallel_for([&](int b, int e) {
    for (int s = b; s < e; ++s) start(s, s);
    observe_act(b, e);
  });
  for (;;) {
    sim.step(phys);
    // task update, episode ends and restarts, next actions: one parallel region
    sim.parallel_for([&](int b, int e) {
      for (int s = b; s < e; ++s) {
        if (episode_of[s] < 0) continue;
        const physics::QuadState& st = sim.state(s);
        const StepOutcome out = cores[s].after_step(st, sim.status(s));
        if (!out.terminated && !out.truncated) continue;
        EpisodeResult& r = res.episodes[episode_of[s]];
        r.exit = out.exit;
        r.success = out.exit == ExitStatus::success;
        r.error = out.exit == ExitStatus::nan ? cores[s].tracker().last_error()
                                              : cores[s].tracker().error(st);
        r.ret = cores[s].episode_return();
        r.steps = cores[s].steps();
        if (r.index < opt.record_trajectories)
          r.trajectory.push_back(sample_of(cores[s], st, r.steps, dt));
        slot_steps[s] += r.steps;
        const int next = episode_of[s] + B;
        if (next < n_eps)
          start(s, next);
        else
          episode_of[s] = -1;
      }
      observe_act(b, e);
    });
    if (std::all_of(episode_of.begin(), episode_of.end(), [](int i) { return i < 0; })) break;
  }
  for (long long n : slot_steps) res.env_steps += n;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace gear::harness
