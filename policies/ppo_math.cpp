// PPO mathematics: GAE, per-task advantage normalisation, the clipped loss and its
// gradients, Gaussian log-probabilities, the learning-rate schedules, running statistics.
#include "policies/ppo_math.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gear::policies {

namespace {
constexpr double kLog2Pi = 1.8378770664093453;  // log(2π)

void check_shape(const char* what, Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows,
                 Eigen::Index want_cols) {
  if (rows != want_rows || cols != want_cols) {
    throw std::invalid_argument(std::string("compute_gae: ") + what + " is " +
                                std::to_string(rows) + "x" + std::to_string(cols) +
                                ", expected " + std::to_string(want_rows) + "x" +
                                std::to_string(want_cols));
  }
}
}  // namespace

void compute_gae(const GaeInput& in, const std::array<double, harness::kTaskCount>& gamma,
                 double lambda, Eigen::MatrixXf& advantages, Eigen::MatrixXf& returns) {
  if (!in.reward || !in.value || !in.last_value || !in.final_value || !in.terminated ||
      !in.truncated || !in.task) {
    throw std::invalid_argument("compute_gae: an input is missing");
  }
  const Eigen::Index n = in.reward->rows(), t_len = in.reward->cols();
  check_shape("value", in.value->rows(), in.value->cols(), n, t_len);
  check_shape("last_value", in.last_value->rows(), 1, n, 1);
  check_shape("final_value", in.final_value->rows(), in.final_value->cols(), n, t_len);
  check_shape("terminated", in.terminated->rows(), in.terminated->cols(), n, t_len);
  check_shape("truncated", in.truncated->rows(), in.truncated->cols(), n, t_len);
  check_shape("task", in.task->rows(), in.task->cols(), n, t_len);
  advantages.resize(n, t_len);
  returns.resize(n, t_len);
  for (Eigen::Index e = 0; e < n; ++e) {
    // backward recursion in double; the chain restarts at every episode end
    double gae = 0.0;
    for (Eigen::Index t = t_len - 1; t >= 0; --t) {
      const bool term = (*in.terminated)(e, t) != 0;
      const bool trunc = (*in.truncated)(e, t) != 0;
      if (term && trunc) {
        throw std::invalid_argument("compute_gae: env " + std::to_string(e) + " step " +
                                    std::to_string(t) + " is both terminated and truncated");
      }
      const int k = (*in.task)(e, t);
      if (k < 0 || k >= harness::kTaskCount) {
        throw std::invalid_argument("compute_gae: task index " + std::to_string(k) +
                                    " out of range");
      }
      const double g = gamma[static_cast<std::size_t>(k)];
      double next_value = 0.0, carry = 0.0;
      if (trunc) {
        next_value = (*in.final_value)(e, t);
      } else if (!term) {
        next_value = t + 1 < t_len ? (*in.value)(e, t + 1) : (*in.last_value)(e);
        carry = 1.0;
      }
      const double v = (*in.value)(e, t);
      const double delta = (*in.reward)(e, t) + g * next_value - v;
      gae = delta + g * lambda * carry * gae;
      advantages(e, t) = static_cast<float>(gae);
      returns(e, t) = static_cast<float>(gae + v);
    }
  }
}

void normalize_advantages_per_task(Eigen::Ref<Eigen::VectorXf> advantages,
                                   const Eigen::Ref<const Eigen::VectorXi>& task, double eps) {
  if (advantages.size() != task.size()) {
    throw std::invalid_argument("normalize_advantages_per_task: " +
                                std::to_string(advantages.size()) + " advantages but " +
                                std::to_string(task.size()) + " task indices");
  }
  std::array<double, harness::kTaskCount> sum{}, sum2{}, count{};
  for (Eigen::Index i = 0; i < task.size(); ++i) {
    const int k = task(i);
    if (k < 0 || k >= harness::kTaskCount) {
      throw std::invalid_argument("normalize_advantages_per_task: task index " +
                                  std::to_string(k) + " out of range");
    }
    sum[k] += advantages(i);
    count[k] += 1;
  }
  std::array<double, harness::kTaskCount> mean{}, inv_std{};
  for (int k = 0; k < harness::kTaskCount; ++k) mean[k] = count[k] > 0 ? sum[k] / count[k] : 0;
  // two-pass variance: exact enough in double for any buffer size
  for (Eigen::Index i = 0; i < task.size(); ++i) {
    const double d = advantages(i) - mean[task(i)];
    sum2[task(i)] += d * d;
  }
  for (int k = 0; k < harness::kTaskCount; ++k) {
    const double var = count[k] > 1 ? sum2[k] / (count[k] - 1) : 0.0;
    inv_std[k] = 1.0 / (std::sqrt(var) + eps);
  }
  for (Eigen::Index i = 0; i < task.size(); ++i) {
    const int k = task(i);
    advantages(i) = static_cast<float>((advantages(i) - mean[k]) * inv_std[k]);
  }
}

template <class S>
void gaussian_log_prob(const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>>& action,
                       const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>>& mean,
                       const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, 1>>& log_std,
                       Eigen::Ref<Eigen::Matrix<S, Eigen::Dynamic, 1>> logp) {
  const Eigen::Index a_dim = action.rows(), b = action.cols();
  if (mean.rows() != a_dim || mean.cols() != b || log_std.size() != a_dim || logp.size() != b) {
    throw std::invalid_argument("gaussian_log_prob: shape mismatch (action " +
                                std::to_string(a_dim) + "x" + std::to_string(b) + ")");
  }
  double norm = 0.0;
  for (Eigen::Index i = 0; i < a_dim; ++i) norm += double(log_std(i)) + 0.5 * kLog2Pi;
  for (Eigen::Index j = 0; j < b; ++j) {
    double q = 0.0;
    for (Eigen::Index i = 0; i < a_dim; ++i) {
      const double z = (double(action(i, j)) - double(mean(i, j))) * std::exp(-double(log_std(i)));
      q += z * z;
    }
    logp(j) = static_cast<S>(-0.5 * q - norm);
  }
}

template <class S>
PpoLossTerms ppo_loss(const PpoSamples<S>& batch,
                      const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>>& mean,
                      const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, 1>>& log_std,
                      const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, 1>>& value,
                      const PpoLossConfig& cfg, int total,
                      Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>* d_mean,
                      Eigen::Matrix<S, Eigen::Dynamic, 1>* d_log_std,
                      Eigen::Matrix<S, Eigen::Dynamic, 1>* d_value) {
  const Eigen::Index a_dim = mean.rows(), b = mean.cols();
  if (batch.action.rows() != a_dim || batch.action.cols() != b || batch.old_mean.rows() != a_dim ||
      batch.old_mean.cols() != b || batch.old_logp.size() != b || batch.advantage.size() != b ||
      batch.ret.size() != b || batch.old_value.size() != b || value.size() != b ||
      log_std.size() != a_dim || batch.old_log_std.size() != a_dim) {
    throw std::invalid_argument("ppo_loss: shape mismatch (mean " + std::to_string(a_dim) + "x" +
                                std::to_string(b) + ")");
  }
  if (total < b || total <= 0) {
    throw std::invalid_argument("ppo_loss: total " + std::to_string(total) +
                                " smaller than the part " + std::to_string(b));
  }
  const double inv_n = 1.0 / total;
  if (d_mean) d_mean->resize(a_dim, b);
  if (d_value) d_value->resize(b);
  if (d_log_std) d_log_std->setZero(a_dim);

  // per-dimension constants of the Gaussians
  double entropy_per_sample = 0.0;
  Eigen::VectorXd inv_std(a_dim), kl_const(a_dim), inv_2var(a_dim), d_ls(a_dim);
  for (Eigen::Index i = 0; i < a_dim; ++i) {
    const double ls = log_std(i), ls_old = batch.old_log_std(i);
    inv_std(i) = std::exp(-ls);
    inv_2var(i) = 0.5 * inv_std(i) * inv_std(i);
    kl_const(i) = ls - ls_old + std::exp(2.0 * ls_old) * inv_2var(i) - 0.5;
    entropy_per_sample += ls + 0.5 * (1.0 + kLog2Pi);
  }
  d_ls.setZero();

  PpoLossTerms out;
  double clipped = 0.0;
  for (Eigen::Index j = 0; j < b; ++j) {
    // log π(a|s) and the ratio
    double q = 0.0, norm = 0.0;
    for (Eigen::Index i = 0; i < a_dim; ++i) {
      const double z = (double(batch.action(i, j)) - double(mean(i, j))) * inv_std(i);
      q += z * z;
      norm += double(log_std(i)) + 0.5 * kLog2Pi;
    }
    const double logp = -0.5 * q - norm;
    const double ratio = std::exp(logp - double(batch.old_logp(j)));
    const double adv = batch.advantage(j);
    const double surr1 = ratio * adv;
    const double surr2 = std::clamp(ratio, 1.0 - cfg.clip, 1.0 + cfg.clip) * adv;
    out.policy -= std::min(surr1, surr2) * inv_n;
    if (std::abs(ratio - 1.0) > cfg.clip) clipped += 1.0;
    // the gradient flows only through the unclipped branch when it is the minimum
    const double g_logp = surr1 <= surr2 ? -surr1 * inv_n : 0.0;

    // bound loss on the mean and KL(old ‖ new)
    double kl = 0.0;
    for (Eigen::Index i = 0; i < a_dim; ++i) {
      const double mu = mean(i, j);
      const double z = (double(batch.action(i, j)) - mu) * inv_std(i);
      const double over = std::max(std::abs(mu) - cfg.bound, 0.0);
      out.bounds += cfg.bounds_coef * over * over * inv_n;
      const double dmu_old = double(batch.old_mean(i, j)) - mu;
      kl += kl_const(i) + dmu_old * dmu_old * inv_2var(i);
      if (d_mean) {
        const double d_bound = 2.0 * cfg.bounds_coef * over * (mu > 0 ? 1.0 : -1.0) * inv_n;
        (*d_mean)(i, j) = static_cast<S>(g_logp * z * inv_std(i) + d_bound);
      }
      d_ls(i) += g_logp * (z * z - 1.0);
    }
    out.kl += kl * inv_n;

    // value loss, pessimistic over the clipped and unclipped predictions
    const double v = value(j), r = batch.ret(j), v_old = batch.old_value(j);
    const double lu = (v - r) * (v - r);
    double lv = lu, dv = v - r;
    if (cfg.value_clip > 0) {
      const double dv_old = v - v_old;
      const double vc = v_old + std::clamp(dv_old, -cfg.value_clip, cfg.value_clip);
      const double lc = (vc - r) * (vc - r);
      if (lc > lu) {
        lv = lc;
        dv = std::abs(dv_old) < cfg.value_clip ? vc - r : 0.0;
      }
    }
    out.value += cfg.value_coef * 0.5 * lv * inv_n;
    if (d_value) (*d_value)(j) = static_cast<S>(cfg.value_coef * dv * inv_n);
  }
  // entropy is state independent: only log σ sees its gradient
  const double share = double(b) * inv_n;
  out.entropy = entropy_per_sample * share;
  if (d_log_std) {
    for (Eigen::Index i = 0; i < a_dim; ++i) {
      (*d_log_std)(i) = static_cast<S>(d_ls(i) - cfg.entropy_coef * share);
    }
  }
  out.clip_frac = clipped * inv_n;
  out.total = out.policy + out.value - cfg.entropy_coef * out.entropy + out.bounds;
  return out;
}

template PpoLossTerms ppo_loss<float>(const PpoSamples<float>&, const Eigen::Ref<const Eigen::MatrixXf>&,
                                      const Eigen::Ref<const Eigen::VectorXf>&,
                                      const Eigen::Ref<const Eigen::VectorXf>&, const PpoLossConfig&,
                                      int, Eigen::MatrixXf*, Eigen::VectorXf*, Eigen::VectorXf*);
template PpoLossTerms ppo_loss<double>(const PpoSamples<double>&,
                                       const Eigen::Ref<const Eigen::MatrixXd>&,
                                       const Eigen::Ref<const Eigen::VectorXd>&,
                                       const Eigen::Ref<const Eigen::VectorXd>&,
                                       const PpoLossConfig&, int, Eigen::MatrixXd*,
                                       Eigen::VectorXd*, Eigen::VectorXd*);
template void gaussian_log_prob<float>(const Eigen::Ref<const Eigen::MatrixXf>&,
                                       const Eigen::Ref<const Eigen::MatrixXf>&,
                                       const Eigen::Ref<const Eigen::VectorXf>&,
                                       Eigen::Ref<Eigen::VectorXf>);
template void gaussian_log_prob<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                        const Eigen::Ref<const Eigen::MatrixXd>&,
                                        const Eigen::Ref<const Eigen::VectorXd>&,
                                        Eigen::Ref<Eigen::VectorXd>);

double next_learning_rate(const LrConfig& cfg, double lr, double kl, double progress) {
  switch (cfg.schedule) {
    case LrSchedule::adaptive_kl:
      if (kl > 2.0 * cfg.kl_target) return std::max(lr / cfg.factor, cfg.min);
      if (kl < 0.5 * cfg.kl_target) return std::min(lr * cfg.factor, cfg.max);
      return lr;
    case LrSchedule::linear: {
      const double p = std::clamp(progress, 0.0, 1.0);
      return cfg.initial + (cfg.min - cfg.initial) * p;
    }
    case LrSchedule::constant: return cfg.initial;
  }
  return lr;
}

void RunningMeanStd::update(double batch_mean, double batch_var, double batch_count) {
  if (batch_count <= 0) return;
  if (count <= 0) {
    mean = batch_mean;
    var = batch_var;
    count = batch_count;
    return;
  }
  const double total = count + batch_count;
  const double delta = batch_mean - mean;
  const double m2 = var * count + batch_var * batch_count + delta * delta * count * batch_count / total;
  mean += delta * batch_count / total;
  var = m2 / total;
  count = total;
}

double RunningMeanStd::stddev(double eps) const { return std::sqrt(var) + eps; }

}  // namespace gear::policies
