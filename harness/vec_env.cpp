// The vectorised training environment (harness/vec_env.h): per-env EnvCore bookkeeping
// fused with BatchSim's thread layout; episode e of env i draws everything from
// Rng::stream(seed of env i, e), so results do not depend on the thread count.
#include "harness/vec_env.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "harness/env_core.h"
#include "harness/observation.h"
#include "physics/batch_sim.h"

namespace gear::harness {

namespace {

void validate(const TrainTasks& c, int n_envs) {
  if (n_envs <= 0)
    throw std::invalid_argument("VecEnv: n_envs must be > 0, got " + std::to_string(n_envs));
  double total = 0;
  for (int t = 0; t < kTaskCount; ++t) {
    const std::string name(to_string(kAllTasks[t]));
    if (!(c.weight[t] >= 0) || !std::isfinite(c.weight[t]))
      throw std::invalid_argument("VecEnv: weight of " + name + " must be finite and >= 0, got " +
                                  std::to_string(c.weight[t]));
    total += c.weight[t];
    if (!(c.cmd[t].lo <= c.cmd[t].hi))
      throw std::invalid_argument("VecEnv: command range of " + name + " has lo > hi (" +
                                  std::to_string(c.cmd[t].lo) + " > " +
                                  std::to_string(c.cmd[t].hi) + ")");
  }
  if (!(total > 0)) throw std::invalid_argument("VecEnv: task weights sum to 0");
  if (c.weight[1] > 0 && !(c.cmd[1].lo > 0))
    throw std::invalid_argument("VecEnv: flip rates must be > 0, range starts at " +
                                std::to_string(c.cmd[1].lo));
}

Task sample_task(const std::array<double, kTaskCount>& w, Rng& rng) {
  double total = 0;
  for (double x : w) total += x;
  double u = rng.uniform() * total;
  for (int t = 0; t < kTaskCount; ++t) {
    if (u < w[t]) return kAllTasks[t];
    u -= w[t];
  }
  for (int t = kTaskCount - 1; t >= 0; --t)
    if (w[t] > 0) return kAllTasks[t];
  return Task::hover;
}

}  // namespace

double sample_train_command(Task task, const CommandRange& range, Rng& rng) {
  switch (task) {
    case Task::hover: return 0.0;
    case Task::roll: {
      // non-zero integers in [lo, hi]
      const int lo = static_cast<int>(std::ceil(range.lo));
      const int hi = static_cast<int>(std::floor(range.hi));
      const int count = hi - lo + 1 - ((lo <= 0 && hi >= 0) ? 1 : 0);
      if (count <= 0) return 0.0;
      int k = lo + rng.integer(0, count - 1);
      if (lo <= 0 && k >= 0) ++k;  // skip 0
      return k;
    }
    case Task::flip:
    case Task::rotate: return rng.uniform(range.lo, range.hi);
  }
  return 0.0;
}

struct VecEnv::Impl {
  TrainTasks cfg;
  int n;
  physics::BatchSim sim;
  double level = 1.0;
  std::vector<EnvCore> cores;
  std::vector<std::uint64_t> env_seed, episode_count;
  std::vector<Task> tasks;
  Eigen::Matrix4Xd phys_actions;
  Eigen::MatrixXf actor, critic, final_critic;
  Eigen::VectorXf reward;
  std::vector<std::uint8_t> terminated, truncated, ended;
  std::vector<FinishedEpisode> finished_slot, finished;

  Impl(const TrainTasks& c, int n_envs, int threads, std::uint64_t seed, int first_env)
      : cfg(c), n(n_envs), sim(n_envs, threads, c.nominal) {
    cores.resize(n);
    env_seed.resize(n);
    episode_count.assign(n, 0);
    for (int i = 0; i < n; ++i) env_seed[i] = Rng::stream(seed, first_env + i).next();
    tasks.assign(n, Task::hover);
    phys_actions.setZero(4, n);
    actor.setZero(obs::kActorDim, n);
    critic.setZero(obs::kCriticDim, n);
    final_critic.setZero(obs::kCriticDim, n);
    reward.setZero(n);
    terminated.assign(n, 0);
    truncated.assign(n, 0);
    ended.assign(n, 0);
    finished_slot.resize(n);
    finished.reserve(n);
  }

  // draw and start env i's next episode, and observe its first state
  void start_episode(int i) {
    Rng rng = Rng::stream(env_seed[i], episode_count[i]++);
    EpisodeSpec spec;
    spec.cmd.task = sample_task(cfg.weight, rng);
    const int t = static_cast<int>(spec.cmd.task);
    spec.cmd.scalar = sample_train_command(spec.cmd.task, cfg.cmd[t], rng);
    spec.task_params = cfg.task_params;
    spec.params = physics::randomize(cfg.nominal, cfg.dr, level, rng);
    draw_start(spec.cmd.task, cfg.start, cfg.task_params, level, spec.params, rng,
               spec.geometry, spec.start);
    sim.reset(i, spec.params, spec.start);
    cores[i].begin(spec, rng, cfg.nominal.control.policy_dt_s);
    tasks[i] = spec.cmd.task;
    cores[i].observe(sim.state(i), cfg.nominal, &cfg.noise, actor.col(i).data(),
                     critic.col(i).data());
  }
};

VecEnv::VecEnv(const TrainTasks& config, int n_envs, int n_threads, std::uint64_t seed,
               int first_env) {
  validate(config, n_envs);
  if (first_env < 0) throw std::invalid_argument("VecEnv: first_env must be >= 0");
  impl_ = std::make_unique<Impl>(config, n_envs, n_threads, seed, first_env);
  reset_all();
}

VecEnv::~VecEnv() = default;

int VecEnv::size() const { return impl_->n; }
int VecEnv::threads() const { return impl_->sim.threads(); }
const TrainTasks& VecEnv::config() const { return impl_->cfg; }
double VecEnv::curriculum() const { return impl_->level; }

void VecEnv::set_curriculum(double level) {
  if (!(level >= 0 && level <= 1))
    throw std::invalid_argument("VecEnv: curriculum level must be in [0, 1], got " +
                                std::to_string(level));
  impl_->level = level;
}

void VecEnv::reset_all() {
  Impl& m = *impl_;
  m.sim.parallel_for([&m](int b, int e) {
    for (int i = b; i < e; ++i) m.start_episode(i);
  });
  m.reward.setZero();
  std::fill(m.terminated.begin(), m.terminated.end(), 0);
  std::fill(m.truncated.begin(), m.truncated.end(), 0);
  m.finished.clear();
}

const Eigen::MatrixXf& VecEnv::actor_obs() const { return impl_->actor; }
const Eigen::MatrixXf& VecEnv::critic_obs() const { return impl_->critic; }
const std::vector<Task>& VecEnv::tasks() const { return impl_->tasks; }

void VecEnv::step(const Eigen::Ref<const Eigen::MatrixXf>& actions) {
  Impl& m = *impl_;
  if (actions.rows() != obs::kActionDim || actions.cols() != m.n)
    throw std::invalid_argument("VecEnv::step: actions must be " +
                                std::to_string(obs::kActionDim) + " x " + std::to_string(m.n) +
                                ", got " + std::to_string(actions.rows()) + " x " +
                                std::to_string(actions.cols()));
  // map actions to physical units (each env's own thrust limit); cheap enough to stay
  // serial, which saves a thread hand-off per step
  for (int i = 0; i < m.n; ++i) {
    m.cores[i].set_action(actions.col(i).cast<double>());
    m.phys_actions.col(i) = physical_action(m.cores[i].action(), m.sim.params(i));
  }
  m.sim.step(m.phys_actions);
  // task update, reward, termination, auto-reset, next observations
  m.sim.parallel_for([&m](int b, int e) {
    float scratch[obs::kActorDim];
    for (int i = b; i < e; ++i) {
      EnvCore& core = m.cores[i];
      const physics::QuadState& s = m.sim.state(i);
      const StepOutcome out = core.after_step(s, m.sim.status(i));
      m.reward[i] = static_cast<float>(out.reward);
      m.terminated[i] = out.terminated;
      m.truncated[i] = out.truncated;
      const bool done = out.terminated || out.truncated;
      m.ended[i] = done;
      if (!done) {
        core.observe(s, m.cfg.nominal, &m.cfg.noise, m.actor.col(i).data(),
                     m.critic.col(i).data());
        continue;
      }
      if (out.exit == ExitStatus::nan)
        m.final_critic.col(i).setZero();
      else
        core.observe(s, m.cfg.nominal, nullptr, scratch, m.final_critic.col(i).data());
      FinishedEpisode& f = m.finished_slot[i];
      f.task = m.tasks[i];
      f.cmd_scalar = core.spec().cmd.scalar;
      f.error = out.exit == ExitStatus::nan ? core.tracker().last_error() : core.tracker().error(s);
      f.ret = core.episode_return();
      f.steps = core.steps();
      f.success = out.exit == ExitStatus::success;
      f.exit = out.exit;
      m.start_episode(i);
    }
  });
  // finished episodes in env order (deterministic)
  m.finished.clear();
  for (int i = 0; i < m.n; ++i)
    if (m.ended[i]) m.finished.push_back(m.finished_slot[i]);
}

const Eigen::VectorXf& VecEnv::reward() const { return impl_->reward; }
const std::vector<std::uint8_t>& VecEnv::terminated() const { return impl_->terminated; }
const std::vector<std::uint8_t>& VecEnv::truncated() const { return impl_->truncated; }
const Eigen::MatrixXf& VecEnv::final_critic_obs() const { return impl_->final_critic; }
const std::vector<FinishedEpisode>& VecEnv::finished() const { return impl_->finished; }

}  // namespace gear::harness
