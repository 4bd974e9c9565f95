// Training-config checks, the curriculum schedule and the --tasks restriction.
#include "policies/train_config.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace gear::policies {

namespace {
[[noreturn]] void bad(const std::string& field, const std::string& what) {
  throw TrainConfigError(field + ": " + what);
}
std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}
}  // namespace

void validate(const TrainConfig& c) {
  const PpoConfig& p = c.ppo;
  if (c.threads < 1) bad("threads", "must be >= 1, got " + std::to_string(c.threads));
  if (c.total_steps < 1) bad("total_steps", "must be >= 1");
  if (c.log_every < 1) bad("log_every", "must be >= 1");
  if (c.checkpoint_every < 1) bad("checkpoint_every", "must be >= 1");
  if (p.n_envs < 1) bad("ppo.n_envs", "must be >= 1, got " + std::to_string(p.n_envs));
  if (p.rollout_steps < 1) bad("ppo.rollout_steps", "must be >= 1");
  if (p.epochs < 1) bad("ppo.epochs", "must be >= 1");
  const std::int64_t batch = c.steps_per_iteration();
  // the rollout buffers hold every sample of an iteration (~1 KB each with the critic's
  // inputs and the guidance): 4M samples are ~4 GB, 64 times the shipped 65,536
  constexpr std::int64_t kMaxBatch = std::int64_t{1} << 22;
  if (batch > kMaxBatch) {
    bad("ppo.n_envs", "n_envs × rollout_steps = " + std::to_string(batch) + " samples per iteration, above " +
                          std::to_string(kMaxBatch));
  }
  if (p.minibatches < 1 || batch % p.minibatches != 0) {
    bad("ppo.minibatches", std::to_string(p.minibatches) + " does not divide n_envs × rollout_steps = " +
                               std::to_string(batch));
  }
  if (batch / p.minibatches < 2 * c.threads) {
    bad("ppo.minibatches", "minibatch of " + std::to_string(batch / p.minibatches) +
                               " samples is too small for " + std::to_string(c.threads) + " threads");
  }
  for (double g : p.gamma)
    if (!(g >= 0 && g <= 1)) bad("ppo.gamma", "must lie in [0, 1], got " + num(g));
  if (!(p.lambda >= 0 && p.lambda <= 1)) bad("ppo.lambda", "must lie in [0, 1], got " + num(p.lambda));
  if (!(p.loss.clip > 0)) bad("ppo.clip", "must be > 0, got " + num(p.loss.clip));
  if (!(p.max_grad_norm >= 0)) bad("ppo.max_grad_norm", "must be >= 0 (0: no clipping)");
  if (!(p.reward_scale > 0)) bad("ppo.reward_scale", "must be > 0, got " + num(p.reward_scale));
  if (!(p.termination_penalty >= 0) || !std::isfinite(p.termination_penalty))
    bad("ppo.termination_penalty", "must be finite and >= 0, got " + num(p.termination_penalty));
  if (!(c.lr.initial > 0)) bad("lr.initial", "must be > 0, got " + num(c.lr.initial));
  if (c.lr.schedule == LrSchedule::adaptive_kl && !(c.lr.min <= c.lr.initial && c.lr.initial <= c.lr.max)) {
    bad("lr", "adaptive_kl needs min <= initial <= max, got " + num(c.lr.min) + ", " + num(c.lr.initial) +
                  ", " + num(c.lr.max));
  }
  if (c.lr.schedule == LrSchedule::adaptive_kl && !(c.lr.kl_target > 0)) {
    bad("lr.kl_target", "must be > 0 with adaptive_kl");
  }
  if (!(c.lr.factor >= 1)) bad("lr.factor", "must be >= 1, got " + num(c.lr.factor));
  const CurriculumConfig& k = c.curriculum;
  if (!(k.start >= 0 && k.start <= 1)) bad("curriculum.start", "must lie in [0, 1], got " + num(k.start));
  if (!(k.end >= 0 && k.end <= 1)) bad("curriculum.end", "must lie in [0, 1], got " + num(k.end));
  if (!(k.ramp_fraction >= 0 && k.ramp_fraction <= 1)) {
    bad("curriculum.ramp_fraction", "must lie in [0, 1], got " + num(k.ramp_fraction));
  }
  if (!(c.guide.coef >= 0) || !std::isfinite(c.guide.coef)) {
    bad("guide.coef", "must be finite and >= 0, got " + num(c.guide.coef));
  }
  for (double w : c.guide.tasks) {
    if (!(w >= 0) || !std::isfinite(w)) bad("guide.tasks", "must be finite and >= 0, got " + num(w));
  }
  if (!(c.guide.until > 0 && std::isfinite(c.guide.until))) {
    bad("guide.until", "must be finite and > 0, got " + num(c.guide.until));
  }
  double w = 0;
  for (double x : c.tasks.weight) {
    if (!(x >= 0) || !std::isfinite(x)) bad("tasks.weights", "must be finite and >= 0, got " + num(x));
    w += x;
  }
  if (!(w > 0)) bad("tasks.weights", "all zero: no task to train");
  // the networks' own minimum (policies/variants.cpp: EMLP splits hidden into channels)
  if (c.agent.hidden < 4) bad("agent.hidden", "must be >= 4, got " + std::to_string(c.agent.hidden));
  if (c.agent.layers < 1) bad("agent.layers", "must be >= 1, got " + std::to_string(c.agent.layers));
  if (c.agent.film_hidden < 1)
    bad("agent.film_hidden", "must be >= 1, got " + std::to_string(c.agent.film_hidden));
}

double termination_penalty(const PpoConfig& p, double progress) {
  if (p.termination_penalty_ramp <= 0) return p.termination_penalty;
  return p.termination_penalty * std::clamp(progress / p.termination_penalty_ramp, 0.0, 1.0);
}

double guide_coef(const GuideConfig& g, double progress) {
  if (g.coef <= 0 || progress >= g.until) return 0.0;
  return g.coef * (1.0 - progress / g.until);
}

double curriculum_level(const CurriculumConfig& c, double progress) {
  const double p = std::clamp(progress, 0.0, 1.0);
  const double ramp = c.ramp_fraction > 0 ? std::min(1.0, p / c.ramp_fraction) : 1.0;
  return c.start + (c.end - c.start) * ramp;
}

void restrict_tasks(TrainConfig& c, const std::vector<harness::Task>& tasks) {
  if (tasks.empty()) throw TrainConfigError("--tasks: empty task list");
  std::array<bool, harness::kTaskCount> keep{};
  for (harness::Task t : tasks) keep[static_cast<int>(t)] = true;
  double w = 0;
  for (int k = 0; k < harness::kTaskCount; ++k) {
    if (!keep[k]) c.tasks.weight[k] = 0;
    w += c.tasks.weight[k];
  }
  if (!(w > 0)) throw TrainConfigError("--tasks: every selected task has weight 0 in the config");
}

std::vector<harness::Task> parse_task_list(const std::string& csv) {
  std::vector<harness::Task> out;
  std::stringstream ss(csv);
  std::string name;
  if (!csv.empty() && csv.back() == ',') throw TrainConfigError("--tasks: an empty task name in \"" + csv + "\"");
  while (std::getline(ss, name, ',')) {
    if (name.empty()) throw TrainConfigError("--tasks: an empty task name in \"" + csv + "\"");
    try {
      const harness::Task t = harness::task_from_string(name);
      if (std::find(out.begin(), out.end(), t) != out.end())
        throw TrainConfigError("--tasks: " + name + " is named twice in \"" + csv + "\"");
      out.push_back(t);
    } catch (const std::invalid_argument& e) {
      throw TrainConfigError(std::string("--tasks: ") + e.what());
    }
  }
  if (out.empty()) throw TrainConfigError("--tasks: no task named in \"" + csv + "\"");
  return out;
}

}  // namespace gear::policies
