// Tests of policies/ppo_math: GAE against a hand-computed sequence with a termination and
// a truncation, per-task advantage normalisation, the PPO loss gradients by central finite
// differences in double (clipped and unclipped branches, value clipping, entropy, bound),
// the split-batch sum, the learning-rate schedules and the running statistics.
#include "policies/ppo_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace gear::policies {
namespace {

TEST(Gae, HandComputedTerminationAndTruncation) {
  // env 0 (task hover, γ 0.9): terminated at t=1, truncated at t=3
  // env 1 (task flip, γ 0.5): no episode end
  const int n = 2, t_len = 5;
  Eigen::MatrixXf reward(n, t_len), value(n, t_len), final_value(n, t_len);
  reward << 1, 2, 3, 4, 5, 1, 1, 1, 1, 1;
  value << 0.5, 1.0, 1.5, 2.0, 2.5, 0, 0, 0, 0, 0;
  final_value.setConstant(99.0f);  // must be ignored except where truncated
  final_value(0, 3) = 10.0f;
  Eigen::VectorXf last_value(n);
  last_value << 3.0f, 2.0f;
  MatrixXu8 term = MatrixXu8::Zero(n, t_len), trunc = MatrixXu8::Zero(n, t_len);
  term(0, 1) = 1;
  trunc(0, 3) = 1;
  Eigen::MatrixXi task(n, t_len);
  task.row(0).setConstant(0);
  task.row(1).setConstant(1);
  GaeInput in{&reward, &value, &last_value, &final_value, &term, &trunc, &task};
  Eigen::MatrixXf adv, ret;
  compute_gae(in, {0.9, 0.5, 0.99, 0.99}, 0.8, adv, ret);

  // by hand: δ4 = 5 + .9·3 − 2.5 = 5.2; δ3 = 4 + .9·10 − 2 = 11 (cut); A2 = 3.3 + .72·11;
  // δ1 = 2 − 1 (terminated, cut); A0 = 1.4 + .72·1
  const double a0[] = {2.12, 1.0, 11.22, 11.0, 5.2};
  // env 1: A4 = 1 + .5·2 = 2, then A_t = 1 + 0.4·A_{t+1}
  const double a1[] = {1.6752, 1.688, 1.72, 1.8, 2.0};
  for (int t = 0; t < t_len; ++t) {
    EXPECT_NEAR(adv(0, t), a0[t], 1e-5) << "t=" << t;
    EXPECT_NEAR(adv(1, t), a1[t], 1e-5) << "t=" << t;
    EXPECT_NEAR(ret(0, t), a0[t] + value(0, t), 1e-5);
    EXPECT_NEAR(ret(1, t), a1[t], 1e-5);
  }
}

TEST(Gae, RejectsBadInput) {
  Eigen::MatrixXf r = Eigen::MatrixXf::Zero(2, 3), v = r, f = r;
  Eigen::VectorXf last = Eigen::VectorXf::Zero(3);  // wrong size
  MatrixXu8 z = MatrixXu8::Zero(2, 3);
  Eigen::MatrixXi task = Eigen::MatrixXi::Zero(2, 3);
  Eigen::MatrixXf adv, ret;
  GaeInput in{&r, &v, &last, &f, &z, &z, &task};
  EXPECT_THROW(compute_gae(in, {0.9, 0.9, 0.9, 0.9}, 0.9, adv, ret), std::invalid_argument);
  last = Eigen::VectorXf::Zero(2);
  MatrixXu8 both = MatrixXu8::Zero(2, 3);
  both(1, 1) = 1;
  GaeInput in2{&r, &v, &last, &f, &both, &both, &task};
  EXPECT_THROW(compute_gae(in2, {0.9, 0.9, 0.9, 0.9}, 0.9, adv, ret), std::invalid_argument);
}

TEST(AdvantageNormalization, PerTaskZeroMeanUnitStd) {
  Eigen::VectorXf adv(7);
  adv << 100, 200, 300, 1, 2, 3, 5;
  Eigen::VectorXi task(7);
  task << 2, 2, 2, 0, 0, 0, 3;  // task 3 has one sample -> 0
  normalize_advantages_per_task(adv, task);
  EXPECT_NEAR(adv(0), -1.0, 1e-6);
  EXPECT_NEAR(adv(1), 0.0, 1e-6);
  EXPECT_NEAR(adv(2), 1.0, 1e-6);
  EXPECT_NEAR(adv(3), -1.0, 1e-6);
  EXPECT_NEAR(adv(5), 1.0, 1e-6);
  EXPECT_NEAR(adv(6), 0.0, 1e-6);
}

// a batch exercising every branch: ratios inside and outside the clip range with both
// signs of advantage, value clipping active and not, means beyond the soft bound
struct LossFixture {
  static constexpr int kA = 4, kB = 8;
  Eigen::MatrixXd action, old_mean, mean;
  Eigen::VectorXd old_logp, old_log_std, log_std, adv, ret, old_value, value;
  PpoLossConfig cfg;

  LossFixture() {
    std::mt19937 gen(7);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    auto fill = [&](Eigen::MatrixXd& m) {
      m.resize(kA, kB);
      for (int j = 0; j < kB; ++j)
        for (int i = 0; i < kA; ++i) m(i, j) = u(gen);
    };
    fill(action);
    fill(mean);
    old_mean = mean + 0.05 * Eigen::MatrixXd::Ones(kA, kB);
    mean(0, 5) = 1.4;   // beyond the bound
    mean(2, 6) = -1.3;  // beyond the bound
    log_std = Eigen::VectorXd::Constant(kA, -0.5);
    log_std(1) = -0.2;
    old_log_std = log_std.array() - 0.03;
    // target ratio per sample, and advantage sign; branch of the min:
    //   0 1.05,+1 inside | 1 0.90,-1 inside | 2 1.50,+1 clipped (no grad)
    //   3 0.60,+1 unclipped is min (grad) | 4 1.30,-1 unclipped is min (grad)
    //   5 0.70,-1 clipped (no grad) | 6 1.10,+0.5 inside | 7 0.5,-2 clipped (no grad)
    const double ratio[kB] = {1.05, 0.90, 1.50, 0.60, 1.30, 0.70, 1.10, 0.5};
    const double a[kB] = {1, -1, 1, 1, -1, -1, 0.5, -2};
    Eigen::VectorXd logp(kB);
    gaussian_log_prob<double>(action, mean, log_std, logp);
    old_logp.resize(kB);
    adv.resize(kB);
    for (int j = 0; j < kB; ++j) {
      old_logp(j) = logp(j) - std::log(ratio[j]);
      adv(j) = a[j];
    }
    old_value.resize(kB);
    value.resize(kB);
    ret.resize(kB);
    // value clip 0.2: samples 0–3 within the clip, 4–7 beyond it in both directions
    old_value << 0.0, 1.0, -1.0, 0.5, 0.0, 0.0, 1.0, 1.0;
    value << 0.1, 0.9, -0.95, 0.6, 0.5, -0.6, 1.4, 0.3;
    ret << 1.0, -0.5, 0.0, 0.55, 0.1, -2.0, 1.1, 0.9;
    cfg.clip = 0.2;
    cfg.value_clip = 0.2;
    cfg.value_coef = 1.5;
    cfg.entropy_coef = 0.01;
    cfg.bounds_coef = 0.3;
    cfg.bound = 1.1;
  }

  PpoLossTerms loss(const Eigen::MatrixXd& m, const Eigen::VectorXd& ls, const Eigen::VectorXd& v,
                    Eigen::MatrixXd* dm = nullptr, Eigen::VectorXd* dls = nullptr,
                    Eigen::VectorXd* dv = nullptr) const {
    PpoSamples<double> s{action, old_logp, old_mean, old_log_std, adv, ret, old_value};
    return ppo_loss<double>(s, m, ls, v, cfg, kB, dm, dls, dv);
  }
};

TEST(PpoLoss, GradientMatchesCentralFiniteDifferences) {
  LossFixture f;
  Eigen::MatrixXd dm;
  Eigen::VectorXd dls, dv;
  f.loss(f.mean, f.log_std, f.value, &dm, &dls, &dv);
  const double h = 1e-6;
  auto check = [](double analytic, double numeric, const char* what, int i) {
    EXPECT_NEAR(analytic, numeric, 1e-7 + 1e-6 * std::abs(numeric)) << what << " " << i;
  };
  for (int j = 0; j < f.kB; ++j) {
    for (int i = 0; i < f.kA; ++i) {
      Eigen::MatrixXd mp = f.mean, mm = f.mean;
      mp(i, j) += h;
      mm(i, j) -= h;
      const double num =
          (f.loss(mp, f.log_std, f.value).total - f.loss(mm, f.log_std, f.value).total) / (2 * h);
      check(dm(i, j), num, "d_mean", j * f.kA + i);
    }
    Eigen::VectorXd vp = f.value, vm = f.value;
    vp(j) += h;
    vm(j) -= h;
    check(dv(j), (f.loss(f.mean, f.log_std, vp).total - f.loss(f.mean, f.log_std, vm).total) / (2 * h),
          "d_value", j);
  }
  for (int i = 0; i < f.kA; ++i) {
    Eigen::VectorXd lp = f.log_std, lm = f.log_std;
    lp(i) += h;
    lm(i) -= h;
    check(dls(i), (f.loss(f.mean, lp, f.value).total - f.loss(f.mean, lm, f.value).total) / (2 * h),
          "d_log_std", i);
  }
}

TEST(PpoLoss, BranchesOfTheClippedObjective) {
  LossFixture f;
  f.cfg.bounds_coef = 0.0;  // isolate the surrogate's gradient
  f.cfg.value_clip = 0.2;
  Eigen::MatrixXd dm;
  Eigen::VectorXd dls, dv;
  const PpoLossTerms t = f.loss(f.mean, f.log_std, f.value, &dm, &dls, &dv);
  // clipped branch is the minimum: no policy gradient at all
  for (int j : {2, 5, 7}) EXPECT_EQ(dm.col(j).norm(), 0.0) << "sample " << j;
  // unclipped branch: non-zero gradient, also outside the clip range (samples 3, 4)
  for (int j : {0, 1, 3, 4, 6}) EXPECT_GT(dm.col(j).norm(), 1e-6) << "sample " << j;
  // ratio outside [0.8, 1.2]: samples 2, 3, 4, 5, 7
  EXPECT_NEAR(t.clip_frac, 5.0 / 8.0, 1e-12);
  // value: sample 4 (v 0.5, old 0, ret 0.1): clipped 0.2 is closer, unclipped dominates ->
  // gradient of the unclipped; sample 5 (v −0.6, old 0, ret −2): clipped −0.2 is farther,
  // dominates and is saturated -> zero gradient
  EXPECT_NEAR(dv(4), f.cfg.value_coef * (0.5 - 0.1) / 8, 1e-12);
  EXPECT_EQ(dv(5), 0.0);
  // without value clipping the gradient is plain (v − R)
  f.cfg.value_clip = 0.0;
  f.loss(f.mean, f.log_std, f.value, &dm, &dls, &dv);
  EXPECT_NEAR(dv(5), f.cfg.value_coef * (-0.6 + 2.0) / 8, 1e-12);
}

// the clipped surrogate's value by hand: −mean(min(ρA, clip(ρ, 1 ± ε)A)) at ratios just
// outside [0.8, 1.2] with advantages of both signs (a wrong bound such as 1 + 2ε changes it)
TEST(PpoLoss, ClippedSurrogateByHand) {
  LossFixture f;
  const double ratio[LossFixture::kB] = {0.75, 0.75, 1.25, 1.25, 1.0, 1.0, 0.75, 1.25};
  const double a[LossFixture::kB] = {1, -1, 1, -1, 1, -1, 2, -2};
  Eigen::VectorXd logp(LossFixture::kB);
  gaussian_log_prob<double>(f.action, f.mean, f.log_std, logp);
  for (int j = 0; j < LossFixture::kB; ++j) {
    f.old_logp(j) = logp(j) - std::log(ratio[j]);
    f.adv(j) = a[j];
  }
  // min terms: 0.75, −0.8, 1.2, −1.25, 1, −1, 1.5, −2.5; sum −1.1
  const PpoLossTerms t = f.loss(f.mean, f.log_std, f.value);
  EXPECT_NEAR(t.policy, 1.1 / 8, 1e-12);
  EXPECT_NEAR(t.clip_frac, 6.0 / 8, 1e-12);
}

TEST(PpoLoss, EntropyAndKlAtIdentity) {
  LossFixture f;
  f.cfg.bounds_coef = 0.0;
  // identical old and new policy: KL 0, ratio 1
  f.old_mean = f.mean;
  f.old_log_std = f.log_std;
  Eigen::VectorXd logp(f.kB);
  gaussian_log_prob<double>(f.action, f.mean, f.log_std, logp);
  f.old_logp = logp;
  const PpoLossTerms t = f.loss(f.mean, f.log_std, f.value);
  EXPECT_NEAR(t.kl, 0.0, 1e-12);
  EXPECT_NEAR(t.clip_frac, 0.0, 1e-12);
  EXPECT_NEAR(t.policy, -f.adv.mean(), 1e-12);
  const double h = f.log_std.sum() + 0.5 * f.kA * (1.0 + std::log(2.0 * M_PI));
  EXPECT_NEAR(t.entropy, h, 1e-12);
}

TEST(PpoLoss, SplitPartsSumToTheWhole) {
  LossFixture f;
  Eigen::MatrixXd dm;
  Eigen::VectorXd dls, dv;
  const PpoLossTerms whole = f.loss(f.mean, f.log_std, f.value, &dm, &dls, &dv);
  PpoLossTerms sum;
  Eigen::VectorXd dls_sum = Eigen::VectorXd::Zero(f.kA);
  for (int part = 0; part < 2; ++part) {
    const int j0 = part * 3, nb = part == 0 ? 3 : f.kB - 3;  // uneven halves
    PpoSamples<double> s{f.action.middleCols(j0, nb), f.old_logp.segment(j0, nb),
                         f.old_mean.middleCols(j0, nb), f.old_log_std, f.adv.segment(j0, nb),
                         f.ret.segment(j0, nb), f.old_value.segment(j0, nb)};
    Eigen::MatrixXd pdm;
    Eigen::VectorXd pdls, pdv;
    const PpoLossTerms t = ppo_loss<double>(s, f.mean.middleCols(j0, nb), f.log_std,
                                            f.value.segment(j0, nb), f.cfg, f.kB, &pdm, &pdls, &pdv);
    sum.total += t.total;
    sum.entropy += t.entropy;
    sum.kl += t.kl;
    dls_sum += pdls;
    EXPECT_LT((pdm - dm.middleCols(j0, nb)).norm(), 1e-14);
    EXPECT_LT((pdv - dv.segment(j0, nb)).norm(), 1e-14);
  }
  EXPECT_NEAR(sum.total, whole.total, 1e-12);
  EXPECT_NEAR(sum.entropy, whole.entropy, 1e-12);
  EXPECT_NEAR(sum.kl, whole.kl, 1e-12);
  EXPECT_LT((dls_sum - dls).norm(), 1e-12);
}

TEST(PpoLoss, FloatMatchesDouble) {
  LossFixture f;
  Eigen::MatrixXd dm;
  Eigen::VectorXd dls, dv;
  const PpoLossTerms td = f.loss(f.mean, f.log_std, f.value, &dm, &dls, &dv);
  const Eigen::MatrixXf a = f.action.cast<float>(), om = f.old_mean.cast<float>(),
                        m = f.mean.cast<float>();
  const Eigen::VectorXf ol = f.old_logp.cast<float>(), ols = f.old_log_std.cast<float>(),
                        ad = f.adv.cast<float>(), r = f.ret.cast<float>(),
                        ov = f.old_value.cast<float>(), ls = f.log_std.cast<float>(),
                        v = f.value.cast<float>();
  PpoSamples<float> s{a, ol, om, ols, ad, r, ov};
  Eigen::MatrixXf dmf;
  Eigen::VectorXf dlsf, dvf;
  const PpoLossTerms tf = ppo_loss<float>(s, m, ls, v, f.cfg, f.kB, &dmf, &dlsf, &dvf);
  EXPECT_NEAR(tf.total, td.total, 1e-5);
  EXPECT_LT((dmf.cast<double>() - dm).norm(), 1e-5);
}

TEST(LearningRate, AdaptiveKlAndSchedules) {
  LrConfig c;
  c.kl_target = 0.01;
  c.factor = 1.5;
  c.min = 1e-5;
  c.max = 1e-3;
  EXPECT_DOUBLE_EQ(next_learning_rate(c, 3e-4, 0.03, 0.0), 2e-4);   // KL > 2·target
  EXPECT_DOUBLE_EQ(next_learning_rate(c, 3e-4, 0.001, 0.0), 4.5e-4);  // KL < target/2
  EXPECT_DOUBLE_EQ(next_learning_rate(c, 3e-4, 0.01, 0.0), 3e-4);
  EXPECT_DOUBLE_EQ(next_learning_rate(c, 1e-3, 0.0, 0.0), 1e-3);     // capped
  EXPECT_DOUBLE_EQ(next_learning_rate(c, 1e-5, 1.0, 0.0), 1e-5);     // floored
  c.schedule = LrSchedule::linear;
  c.initial = 1e-3;
  EXPECT_NEAR(next_learning_rate(c, 0, 0, 0.5), 0.5 * (1e-3 + 1e-5), 1e-15);
  c.schedule = LrSchedule::constant;
  EXPECT_DOUBLE_EQ(next_learning_rate(c, 7, 1, 0.3), 1e-3);
}

TEST(RunningMeanStd, MergesLikeOneBatch) {
  std::mt19937 gen(3);
  std::normal_distribution<double> nd(4.0, 2.0);
  std::vector<double> x(1000);
  for (auto& v : x) v = nd(gen);
  RunningMeanStd rms;
  for (int chunk = 0; chunk < 4; ++chunk) {
    double m = 0, s = 0;
    for (int i = 0; i < 250; ++i) m += x[chunk * 250 + i];
    m /= 250;
    for (int i = 0; i < 250; ++i) s += (x[chunk * 250 + i] - m) * (x[chunk * 250 + i] - m);
    rms.update(m, s / 250, 250);
  }
  double m = 0, s = 0;
  for (double v : x) m += v;
  m /= 1000;
  for (double v : x) s += (v - m) * (v - m);
  EXPECT_NEAR(rms.mean, m, 1e-12);
  EXPECT_NEAR(rms.var, s / 1000, 1e-10);
  EXPECT_EQ(rms.count, 1000);
}

}  // namespace
}  // namespace gear::policies
