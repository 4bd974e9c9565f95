// The PPO training loop (policies/trainer.h): segment start, rollout over worker
// threads, targets (GAE, value and advantage normalisation), minibatch epochs split over
// threads, learning rate, log rows.
#include "policies/trainer.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <tuple>
#include <numeric>
#include <stdexcept>
#include <string>

#include "comm/comm.h"
#include "harness/observation.h"
#include "policies/trainer_internal.h"

namespace gear::policies {

namespace obs = harness::obs;

namespace {
constexpr double kLog2Pi = 1.8378770664093453;

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
}  // namespace

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t tag, std::uint64_t index) {
  Rng r = Rng::stream(seed ^ (tag * 0xA24BAED4963EE407ull), index);
  return r.next();
}

struct Trainer::ThreadBuffers {
  int e0 = 0, e1 = 0;  // env slice
  // bootstrap of truncated episodes and of the rollout's last step
  Eigen::MatrixXf boot_obs;
  Eigen::VectorXi boot_task, task_now;
  Eigen::VectorXf boot_value;
  std::vector<int> boot_env;
  // update: gathered part of a minibatch and its gradients
  std::unique_ptr<Agent::Workspace> ws;
  Eigen::MatrixXf a_obs, c_obs, action, old_mean, mean_out, d_mean, teacher;
  double guide_loss = 0;
  Eigen::VectorXi task;
  Eigen::VectorXf old_logp, adv, ret, old_value, value_out, d_value, d_log_std;
  PpoLossTerms terms;
};

Trainer::Trainer(const TrainConfig& config, std::unique_ptr<Agent> agent)
    : config_(config), agent_(std::move(agent)), pool_(config.threads), accum_(std::make_unique<Accum>()) {
  validate(config_);
  if (!agent_) throw std::invalid_argument("Trainer: no agent");
  n_ = config_.ppo.n_envs;
  t_len_ = config_.ppo.rollout_steps;
  if (comm::split_training()) {
    rank_ = comm::rank();
    ranks_ = comm::size();
  }
  if (ranks_ > n_)
    throw std::invalid_argument("mpirun -np " + std::to_string(ranks_) + ": more ranks than ppo.n_envs (" +
                                std::to_string(n_) + ")");
  std::tie(e_lo_, e_hi_) = split_range(n_, ranks_, rank_);
  min_log_std_.resize(obs::kActionDim);
  for (int i = 0; i < obs::kActionDim; ++i) {  // action 0 the collective thrust, 1-3 the body rates
    const double floor = i == 0 ? config_.ppo.min_action_std.thrust : config_.ppo.min_action_std.rates;
    min_log_std_(i) = floor > 0 ? static_cast<float>(std::log(floor)) : -std::numeric_limits<float>::infinity();
  }
  const Eigen::Index b = static_cast<Eigen::Index>(n_) * t_len_;
  obs_actor_.resize(obs::kActorDim, b);
  obs_critic_.resize(obs::kCriticDim, b);
  action_.resize(obs::kActionDim, b);
  mean_.resize(obs::kActionDim, b);
  logp_.resize(b);
  value_net_.resize(b);
  reward_.resize(n_, t_len_);
  value_.resize(n_, t_len_);
  final_value_.resize(n_, t_len_);
  terminated_.resize(n_, t_len_);
  truncated_.resize(n_, t_len_);
  task_.resize(n_, t_len_);
  last_value_.resize(n_);
  noise_rng_.resize(n_);
  perm_.resize(b);
  lr_ = config_.lr.initial;
  if (config_.guide.coef > 0) {
    teacher_ = std::make_unique<harness::GeometricController>(config_.tasks.nominal,
                                                               config_.tasks.task_params);
    teacher_action_.resize(obs::kActionDim, b);
  }

  const int threads = pool_.size();
  const int mb = static_cast<int>(b / config_.ppo.minibatches);
  const int part_max = ((mb + ranks_ - 1) / ranks_ + threads - 1) / threads;
  for (int k = 0; k < threads; ++k) {
    auto tb = std::make_unique<ThreadBuffers>();
    std::tie(tb->e0, tb->e1) = split_range(e_hi_ - e_lo_, threads, k);
    tb->e0 += e_lo_;
    tb->e1 += e_lo_;
    const int ne = tb->e1 - tb->e0;
    tb->boot_obs.resize(obs::kCriticDim, ne);
    tb->boot_task.resize(ne);
    tb->task_now.resize(ne);
    tb->boot_value.resize(ne);
    tb->boot_env.resize(ne);
    tb->ws = agent_->make_workspace();
    tb->a_obs.resize(obs::kActorDim, part_max);
    tb->c_obs.resize(obs::kCriticDim, part_max);
    tb->action.resize(obs::kActionDim, part_max);
    tb->old_mean.resize(obs::kActionDim, part_max);
    if (teacher_) tb->teacher.resize(obs::kActionDim, part_max);
    tb->task.resize(part_max);
    tb->old_logp.resize(part_max);
    tb->adv.resize(part_max);
    tb->ret.resize(part_max);
    tb->old_value.resize(part_max);
    tb_.push_back(std::move(tb));
  }
  clock_start_ = std::chrono::steady_clock::now();
}

Trainer::~Trainer() = default;

std::int64_t Trainer::total_iterations() const {
  const std::int64_t per = config_.steps_per_iteration();
  return (config_.total_steps + per - 1) / per;
}

void Trainer::start_segment() {
  const std::uint64_t segment = static_cast<std::uint64_t>(iteration_ / config_.checkpoint_every);
  env_.reset();  // free the old one first: only one set of Bullet worlds at a time
  env_ = std::make_unique<harness::VecEnv>(config_.tasks, e_hi_ - e_lo_, config_.threads,
                                           derive_seed(config_.seed, kTagEnv, segment), e_lo_);
  env_->set_curriculum(curriculum_);
  env_->reset_all();
  const std::uint64_t noise_seed = derive_seed(config_.seed, kTagNoise, segment);
  for (int e = 0; e < n_; ++e) noise_rng_[e] = Rng::stream(noise_seed, static_cast<std::uint64_t>(e));
}

double Trainer::denormalize(double v, int task) const {
  if (!config_.ppo.normalize_value) return v;
  const RunningMeanStd& s = value_stats_[task];
  return v * s.stddev() + s.mean;
}

void Trainer::observe_and_act(int t, int e0, int e1, ThreadBuffers& tb) {
  const int n = e1 - e0;
  const Eigen::Index c0 = static_cast<Eigen::Index>(t) * n_ + e0;
  // env_ holds this rank's block: its column of env e is e − e_lo_
  obs_actor_.middleCols(c0, n) = env_->actor_obs().middleCols(e0 - e_lo_, n);
  obs_critic_.middleCols(c0, n) = env_->critic_obs().middleCols(e0 - e_lo_, n);
  const std::vector<harness::Task>& tasks = env_->tasks();
  for (int e = e0; e < e1; ++e) task_(e, t) = static_cast<int>(tasks[e - e_lo_]);
  agent_->act_mean(obs_actor_.middleCols(c0, n), mean_.middleCols(c0, n));
  if (teacher_ && guide_coef(config_.guide, double(steps_) / double(config_.total_steps)) > 0) {
    teacher_->act(obs_actor_.middleCols(c0, n), teacher_action_.middleCols(c0, n));
  }
  agent_->value(obs_critic_.middleCols(c0, n), task_.col(t).segment(e0, n), value_net_.segment(c0, n));

  // Gaussian sample and its log-probability (same formula as ppo_loss, from the floats)
  double norm = 0.0;
  std::array<double, obs::kActionDim> sigma{}, inv_sigma{};
  for (int i = 0; i < obs::kActionDim; ++i) {
    sigma[i] = std::exp(double(old_log_std_(i)));
    inv_sigma[i] = std::exp(-double(old_log_std_(i)));
    norm += double(old_log_std_(i)) + 0.5 * kLog2Pi;
  }
  for (int e = e0; e < e1; ++e) {
    const Eigen::Index c = c0 + (e - e0);
    Rng& rng = noise_rng_[e];
    double q = 0.0;
    for (int i = 0; i < obs::kActionDim; ++i) {
      const float mu = mean_(i, c);
      const float a = static_cast<float>(mu + sigma[i] * rng.normal());
      action_(i, c) = a;
      const double z = (double(a) - double(mu)) * inv_sigma[i];
      q += z * z;
    }
    logp_(c) = static_cast<float>(-0.5 * q - norm);
    value_(e, t) = static_cast<float>(denormalize(value_net_(c), task_(e, t)));
  }
}

void Trainer::record_step(int t, int e0, int e1, ThreadBuffers& tb) {
  const Eigen::VectorXf& r = env_->reward();
  const std::vector<std::uint8_t>& term = env_->terminated();
  const std::vector<std::uint8_t>& trunc = env_->truncated();
  const float scale = static_cast<float>(config_.ppo.reward_scale);
  const float penalty = static_cast<float>(termination_penalty(
      config_.ppo, double(steps_) / double(config_.total_steps)));
  int nb = 0;
  for (int e = e0; e < e1; ++e) {
    const int l = e - e_lo_;  // env_'s column
    if (!std::isfinite(r(l))) {
      throw std::runtime_error("Trainer: non-finite reward from env " + std::to_string(e) +
                               " at iteration " + std::to_string(iteration_));
    }
    reward_(e, t) = (term[l] ? r(l) - penalty : r(l)) * scale;
    terminated_(e, t) = term[l];
    truncated_(e, t) = trunc[l];
    final_value_(e, t) = 0.0f;
    if (trunc[l]) {
      tb.boot_obs.col(nb) = env_->final_critic_obs().col(l);
      tb.boot_task(nb) = task_(e, t);
      tb.boot_env[nb] = e;
      ++nb;
    }
  }
  if (nb == 0) return;
  agent_->value(tb.boot_obs.leftCols(nb), tb.boot_task.head(nb), tb.boot_value.head(nb));
  for (int j = 0; j < nb; ++j) {
    final_value_(tb.boot_env[j], t) = static_cast<float>(denormalize(tb.boot_value(j), tb.boot_task(j)));
  }
}

void Trainer::rollout() {
  // a stage that starts (or a run resumed) with σ below the floor samples at the floor
  if (config_.ppo.min_action_std.on()) agent_->floor_log_std(min_log_std_);
  old_log_std_ = agent_->log_std();
  if (old_log_std_.size() != obs::kActionDim) {
    throw std::runtime_error("Trainer: agent log_std has " + std::to_string(old_log_std_.size()) +
                             " entries, expected " + std::to_string(obs::kActionDim));
  }
  for (int t = 0; t < t_len_; ++t) {
    pool_.run([&](int k) {
      ThreadBuffers& tb = *tb_[k];
      if (t > 0) record_step(t - 1, tb.e0, tb.e1, tb);
      observe_and_act(t, tb.e0, tb.e1, tb);
    });
    env_->step(action_.middleCols(static_cast<Eigen::Index>(t) * n_ + e_lo_, e_hi_ - e_lo_));
    accum_->add_episodes(env_->finished());
  }
  pool_.run([&](int k) {
    ThreadBuffers& tb = *tb_[k];
    record_step(t_len_ - 1, tb.e0, tb.e1, tb);
    // bootstrap value of the state after the last step (the current episodes' tasks)
    const int n = tb.e1 - tb.e0;
    const std::vector<harness::Task>& tasks = env_->tasks();
    for (int e = tb.e0; e < tb.e1; ++e) tb.task_now(e - tb.e0) = static_cast<int>(tasks[e - e_lo_]);
    agent_->value(env_->critic_obs().middleCols(tb.e0 - e_lo_, n), tb.task_now.head(n),
                  last_value_.segment(tb.e0, n));
    for (int e = tb.e0; e < tb.e1; ++e) {
      last_value_(e) = static_cast<float>(denormalize(last_value_(e), tb.task_now(e - tb.e0)));
    }
  });
}

void Trainer::gather_rollout() {
  if (ranks_ == 1) return;
  // rank r's part of every rollout buffer, in one fixed order: per step its env columns
  // of the sample matrices (contiguous) and its env rows of the N × T matrices
  const auto visit = [&](int lo, int hi, const auto& io) {
    const int nl = hi - lo;
    const auto f = [&](float* p, Eigen::Index n) { io(p, sizeof(float) * static_cast<size_t>(n)); };
    for (int t = 0; t < t_len_; ++t) {
      const Eigen::Index c0 = static_cast<Eigen::Index>(t) * n_ + lo;
      f(obs_actor_.col(c0).data(), Eigen::Index(obs::kActorDim) * nl);
      f(obs_critic_.col(c0).data(), Eigen::Index(obs::kCriticDim) * nl);
      f(action_.col(c0).data(), Eigen::Index(obs::kActionDim) * nl);
      f(mean_.col(c0).data(), Eigen::Index(obs::kActionDim) * nl);
      if (teacher_) f(teacher_action_.col(c0).data(), Eigen::Index(obs::kActionDim) * nl);
      f(logp_.data() + c0, nl);
      f(reward_.col(t).data() + lo, nl);
      f(value_.col(t).data() + lo, nl);
      f(final_value_.col(t).data() + lo, nl);
      io(terminated_.col(t).data() + lo, static_cast<size_t>(nl));
      io(truncated_.col(t).data() + lo, static_cast<size_t>(nl));
      io(task_.col(t).data() + lo, sizeof(int) * static_cast<size_t>(nl));
    }
    f(last_value_.data() + lo, nl);
  };
  std::string mine;
  visit(e_lo_, e_hi_, [&](const void* p, size_t bytes) { mine.append(static_cast<const char*>(p), bytes); });
  const std::vector<std::string> all = comm::allgather(mine);
  for (int r = 0; r < ranks_; ++r) {
    if (r == rank_) continue;
    const auto [lo, hi] = split_range(n_, ranks_, r);
    size_t at = 0;
    const std::string& part = all[static_cast<size_t>(r)];
    visit(lo, hi, [&](void* p, size_t bytes) {
      if (at + bytes > part.size()) throw std::runtime_error("Trainer: rank " + std::to_string(r) + " sent a short rollout");
      std::memcpy(p, part.data() + at, bytes);
      at += bytes;
    });
    if (at != part.size()) throw std::runtime_error("Trainer: rank " + std::to_string(r) + " sent a long rollout");
  }
}

void Trainer::compute_targets() {
  GaeInput in{&reward_, &value_, &last_value_, &final_value_, &terminated_, &truncated_, &task_};
  compute_gae(in, config_.ppo.gamma, config_.ppo.lambda, adv_, ret_);
  const Eigen::Index b = adv_.size();
  Eigen::Map<Eigen::VectorXf> adv(adv_.data(), b), ret(ret_.data(), b), value(value_.data(), b);
  Eigen::Map<const Eigen::VectorXi> task(task_.data(), b);
  if (config_.ppo.normalize_value) {
    // per-task statistics of this rollout's returns, merged into the running ones; the
    // critic learns targets in that normalised space (one scale per head)
    std::array<double, harness::kTaskCount> sum{}, sum2{}, cnt{};
    for (Eigen::Index i = 0; i < b; ++i) {
      sum[task(i)] += ret(i);
      cnt[task(i)] += 1;
    }
    for (int k = 0; k < harness::kTaskCount; ++k) sum[k] = cnt[k] > 0 ? sum[k] / cnt[k] : 0;
    for (Eigen::Index i = 0; i < b; ++i) {
      const double d = ret(i) - sum[task(i)];
      sum2[task(i)] += d * d;
    }
    for (int k = 0; k < harness::kTaskCount; ++k) {
      if (cnt[k] > 0) value_stats_[k].update(sum[k], sum2[k] / cnt[k], cnt[k]);
    }
    for (Eigen::Index i = 0; i < b; ++i) {
      const RunningMeanStd& s = value_stats_[task(i)];
      const double inv = 1.0 / s.stddev();
      ret(i) = static_cast<float>((ret(i) - s.mean) * inv);
      value_net_(i) = static_cast<float>((value(i) - s.mean) * inv);
    }
  } else {
    value_net_ = value;
  }
  normalize_advantages_per_task(adv, task);
}

void Trainer::update() {
  const int b = static_cast<int>(adv_.size());
  const int mb = b / config_.ppo.minibatches;
  const int threads = pool_.size();
  // this rank's share of every minibatch (all of it on one rank); its threads split that
  const auto [q0, q1] = split_range(mb, ranks_, rank_);
  // sums the gradient over the ranks (exact in double for two ranks, so one rank of two
  // threads and two ranks of one thread give the same float sum)
  std::function<void(Eigen::VectorXf&)> over_ranks;
  if (ranks_ > 1)
    over_ranks = [](Eigen::VectorXf& g) {
      std::vector<double> d(g.data(), g.data() + g.size());
      comm::allreduce_sum(d);
      for (Eigen::Index i = 0; i < g.size(); ++i) g(i) = static_cast<float>(d[static_cast<size_t>(i)]);
    };
  const float* adv = adv_.data();
  const float* ret = ret_.data();
  const int* task = task_.data();
  std::vector<Agent::Workspace*> ws;
  for (auto& tb : tb_) ws.push_back(tb->ws.get());
  const double progress = double(steps_) / double(config_.total_steps);
  const double guide = teacher_ ? guide_coef(config_.guide, progress) : 0.0;

  for (int epoch = 0; epoch < config_.ppo.epochs; ++epoch) {
    // Fisher–Yates with a stream of (seed, iteration, epoch)
    std::iota(perm_.begin(), perm_.end(), 0);
    Rng rng = Rng::stream(derive_seed(config_.seed, kTagShuffle, static_cast<std::uint64_t>(iteration_)),
                          static_cast<std::uint64_t>(epoch));
    for (int i = b - 1; i > 0; --i) std::swap(perm_[i], perm_[rng.integer(0, i)]);

    for (int m = 0; m < config_.ppo.minibatches; ++m) {
      const Eigen::VectorXf log_std = agent_->log_std();
      pool_.run([&](int k) {
        ThreadBuffers& tb = *tb_[k];
        const auto [p0, p1] = split_range(q1 - q0, threads, k);
        const int n = p1 - p0;
        const int* idx = perm_.data() + static_cast<std::ptrdiff_t>(m) * mb + q0 + p0;
        for (int j = 0; j < n; ++j) {
          const int s = idx[j];
          tb.a_obs.col(j) = obs_actor_.col(s);
          tb.c_obs.col(j) = obs_critic_.col(s);
          tb.action.col(j) = action_.col(s);
          tb.old_mean.col(j) = mean_.col(s);
          if (guide > 0) tb.teacher.col(j) = teacher_action_.col(s);
          tb.task(j) = task[s];
          tb.old_logp(j) = logp_(s);
          tb.adv(j) = adv[s];
          tb.ret(j) = ret[s];
          tb.old_value(j) = value_net_(s);
        }
        agent_->zero_grad(*tb.ws);
        agent_->forward_train(*tb.ws, tb.a_obs.leftCols(n), tb.c_obs.leftCols(n), tb.task.head(n),
                              tb.mean_out, tb.value_out);
        PpoSamples<float> samples{tb.action.leftCols(n), tb.old_logp.head(n), tb.old_mean.leftCols(n),
                                  old_log_std_,          tb.adv.head(n),      tb.ret.head(n),
                                  tb.old_value.head(n)};
        tb.terms = ppo_loss<float>(samples, tb.mean_out, log_std, tb.value_out, config_.ppo.loss, mb,
                                   &tb.d_mean, &tb.d_log_std, &tb.d_value);
        tb.guide_loss = 0;
        if (guide > 0) {  // L_g = Σ guide·w_task · ½‖μ − a_T‖² / mb, added to the PPO gradient
          for (int j = 0; j < n; ++j) {
            const double w = guide * config_.guide.tasks[tb.task(j)] / mb;
            if (w == 0) continue;
            const auto diff = tb.mean_out.col(j) - tb.teacher.col(j);
            tb.d_mean.col(j) += static_cast<float>(w) * diff;
            tb.guide_loss += 0.5 * w * double(diff.squaredNorm());
          }
        }
        agent_->backward_train(*tb.ws, tb.d_mean, tb.d_value, tb.d_log_std);
      });
      PpoLossTerms sum;
      double guide_loss = 0;
      for (const auto& tb : tb_) {
        guide_loss += tb->guide_loss;
        sum.policy += tb->terms.policy;
        sum.value += tb->terms.value;
        sum.entropy += tb->terms.entropy;
        sum.kl += tb->terms.kl;
        sum.clip_frac += tb->terms.clip_frac;
        sum.total += tb->terms.total;
      }
      if (ranks_ > 1) {
        std::vector<double> v{sum.policy, sum.value, sum.entropy, sum.kl, sum.clip_frac, sum.total, guide_loss};
        comm::allreduce_sum(v);
        sum.policy = v[0], sum.value = v[1], sum.entropy = v[2], sum.kl = v[3], sum.clip_frac = v[4];
        sum.total = v[5], guide_loss = v[6];
      }
      if (!std::isfinite(sum.total)) {
        throw std::runtime_error("Trainer: non-finite PPO loss at iteration " + std::to_string(iteration_) +
                                 " epoch " + std::to_string(epoch) + " (policy " +
                                 std::to_string(sum.policy) + ", value " + std::to_string(sum.value) +
                                 "): the training diverged; a lower learning rate (lr) or gradient clipping "
                                 "(ppo.max_grad_norm) usually keeps it finite");
      }
      const double grad_norm = agent_->apply_gradients(ws, lr_, config_.ppo.max_grad_norm, over_ranks);
      if (config_.ppo.min_action_std.on()) agent_->floor_log_std(min_log_std_);
      accum_->add_minibatch(sum, grad_norm, guide_loss);
      lr_ = next_learning_rate(config_.lr, lr_, sum.kl, progress);
    }
  }
}

bool Trainer::iterate() {
  if (done()) return false;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = process_cpu_s();
  curriculum_ = curriculum_level(config_.curriculum, double(steps_) / double(config_.total_steps));
  if (!env_ || at_segment_start()) {
    start_segment();
  } else {
    env_->set_curriculum(curriculum_);
  }
  if (config_.lr.schedule != LrSchedule::adaptive_kl) {
    lr_ = next_learning_rate(config_.lr, lr_, 0.0, double(steps_) / double(config_.total_steps));
  }
  rollout();
  gather_rollout();
  const auto t1 = std::chrono::steady_clock::now();
  compute_targets();
  update();
  // the next rollout normalises with statistics that include this one (updated after the
  // epochs so that the epochs see the same normalisation as the rollout did)
  agent_->update_normalizer(obs_actor_, obs_critic_);
  const auto t2 = std::chrono::steady_clock::now();
  accum_->cpu_s += process_cpu_s() - cpu0;
  finish_iteration(std::chrono::duration<double>(t1 - t0).count(),
                   std::chrono::duration<double>(t2 - t1).count());
  return iteration_ % config_.log_every == 0 || done();
}

void Trainer::finish_iteration(double rollout_s, double update_s) {
  ++iteration_;
  steps_ += config_.steps_per_iteration();
  const auto now = std::chrono::steady_clock::now();
  wall_s_ = wall_base_s_ + std::chrono::duration<double>(now - clock_start_).count();
  Accum& a = *accum_;
  a.iterations += 1;
  a.steps += config_.steps_per_iteration();
  a.rollout_s += rollout_s;
  a.update_s += update_s;
  a.action_std += std::exp(double(old_log_std_.array().mean()));
  if (iteration_ % config_.log_every != 0 && !done()) return;

  if (ranks_ > 1) {  // episode statistics of every rank's envs
    std::vector<double> v;
    for (int k = 0; k < harness::kTaskCount; ++k)
      v.insert(v.end(), {double(a.episodes[k]), a.ret[k], a.success[k], a.length[k], a.error[k]});
    comm::allreduce_sum(v);
    for (int k = 0; k < harness::kTaskCount; ++k) {
      a.episodes[k] = static_cast<std::int64_t>(v[5 * k]);
      a.ret[k] = v[5 * k + 1], a.success[k] = v[5 * k + 2], a.length[k] = v[5 * k + 3], a.error[k] = v[5 * k + 4];
    }
  }
  TrainLogRow row;
  row.iteration = iteration_;
  row.steps = steps_;
  row.wall_s = wall_s_;
  row.rollout_s = a.rollout_s;
  row.update_s = a.update_s;
  row.cpu_s = a.cpu_s;
  row.sps = double(a.steps) / std::max(1e-9, a.rollout_s + a.update_s);
  row.lr = lr_;
  row.curriculum = curriculum_;
  const double mbs = std::max(1.0, double(a.minibatches));
  row.policy_loss = a.policy / mbs;
  row.value_loss = a.value / mbs;
  row.entropy = a.entropy / mbs;
  row.kl = a.kl / mbs;
  row.clip_frac = a.clip_frac / mbs;
  row.grad_norm = a.grad_norm / mbs;
  row.action_std = a.action_std / double(a.iterations);
  row.guide_loss = a.guide / mbs;
  for (int k = 0; k < harness::kTaskCount; ++k) {
    const double n = double(a.episodes[k]);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    row.episodes[k] = a.episodes[k];
    row.ret[k] = n > 0 ? a.ret[k] / n : nan;
    row.success[k] = n > 0 ? a.success[k] / n : nan;
    row.length[k] = n > 0 ? a.length[k] / n : nan;
    row.error[k] = n > 0 ? a.error[k] / n : nan;
  }
  log_.push_back(row);
  a = Accum{};
}

}  // namespace gear::policies
