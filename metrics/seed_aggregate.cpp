// Across-seed aggregation: t-intervals and the stratified-bootstrap IQM (rliable).
#include "metrics/seed_aggregate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gear::metrics {
namespace {

// continued fraction of the regularised incomplete beta (modified Lentz)
double beta_cf(double a, double b, double x) {
  constexpr double kTiny = 1e-300, kEps = 1e-15;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1) * (a + m2));
    d = 1 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1));
    d = 1 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < kEps) break;
  }
  return h;
}

// I_x(a, b)
double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * beta_cf(a, b, x) / a;
  return 1 - front * beta_cf(b, a, 1 - x) / b;
}

// numpy.percentile's default (linear interpolation between order statistics)
double percentile_sorted(const std::vector<double>& sorted, double q) {
  const double pos = q * (sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (pos - i) * (sorted[i + 1] - sorted[i]);
}

}  // namespace

double student_t_quantile(int df, double alpha) {
  if (df < 1) throw std::invalid_argument("student_t_quantile: df must be >= 1");
  if (!(alpha > 0 && alpha < 1)) throw std::invalid_argument("student_t_quantile: alpha in (0, 1)");
  // two-sided tail mass of |T| > t is I_{df/(df+t²)}(df/2, 1/2); find where it is alpha
  auto tail = [df](double t) { return incomplete_beta(0.5 * df, 0.5, df / (df + t * t)); };
  double lo = 0, hi = 1;
  while (tail(hi) > alpha) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tail(mid) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

MeanCI mean_ci(const std::vector<double>& x) {
  if (x.empty()) throw std::invalid_argument("mean_ci: no values");
  MeanCI r;
  r.n = static_cast<int>(x.size());
  double sum = 0;
  for (double v : x) {
    if (!std::isfinite(v)) throw std::invalid_argument("mean_ci: non-finite value");
    sum += v;
  }
  r.mean = sum / r.n;
  r.lo = r.hi = r.mean;
  if (r.n < 2) return r;
  double ss = 0;
  for (double v : x) ss += (v - r.mean) * (v - r.mean);
  const double sem = std::sqrt(ss / (r.n - 1) / r.n);
  const double half = student_t_quantile(r.n - 1) * sem;
  r.lo = r.mean - half;
  r.hi = r.mean + half;
  return r;
}

double iqm(std::vector<double> x) {
  if (x.empty()) throw std::invalid_argument("iqm: no values");
  std::sort(x.begin(), x.end());
  const std::size_t cut = x.size() / 4;  // floor(0.25 n), as scipy
  double sum = 0;
  for (std::size_t i = cut; i < x.size() - cut; ++i) sum += x[i];
  return sum / static_cast<double>(x.size() - 2 * cut);
}

IqmCI iqm_stratified_bootstrap(const std::vector<std::vector<double>>& scores, Rng& rng, int reps,
                               double confidence) {
  if (scores.empty()) throw std::invalid_argument("iqm_stratified_bootstrap: no tasks");
  const std::size_t runs = scores[0].size();
  for (const auto& task : scores)
    if (task.size() != runs)
      throw std::invalid_argument("iqm_stratified_bootstrap: every task needs the same number of runs");
  if (runs < 3)
    throw std::invalid_argument("iqm_stratified_bootstrap: needs >= 3 runs per task, got " +
                                std::to_string(runs));
  if (reps < 1) throw std::invalid_argument("iqm_stratified_bootstrap: reps must be >= 1");
  if (!(confidence > 0 && confidence < 1))
    throw std::invalid_argument("iqm_stratified_bootstrap: confidence in (0, 1)");

  std::vector<double> all;
  for (const auto& task : scores) all.insert(all.end(), task.begin(), task.end());
  IqmCI r;
  r.iqm = iqm(all);
  r.reps = reps;

  std::vector<double> sample(all.size()), stats(reps);
  const int n_runs = static_cast<int>(runs);
  for (int b = 0; b < reps; ++b) {
    std::size_t k = 0;
    for (const auto& task : scores)
      for (std::size_t j = 0; j < runs; ++j) sample[k++] = task[rng.integer(0, n_runs - 1)];
    stats[b] = iqm(sample);
  }
  std::sort(stats.begin(), stats.end());
  const double tail = 0.5 * (1 - confidence);
  r.lo = percentile_sorted(stats, tail);
  r.hi = percentile_sorted(stats, 1 - tail);
  return r;
}

namespace {

const SplitMetrics* find_row(const std::vector<SplitMetrics>& rows, harness::Task t, Split s) {
  for (const auto& m : rows)
    if (m.task == t && m.split == s) return &m;
  return nullptr;
}

}  // namespace

std::vector<SeedAggregate> aggregate_seeds(const std::vector<std::vector<SplitMetrics>>& per_seed) {
  if (per_seed.empty()) throw std::invalid_argument("aggregate_seeds: no seeds");
  std::vector<SeedAggregate> out;
  for (const auto& row0 : per_seed[0]) {
    std::vector<double> sr, scd, err;
    for (std::size_t s = 0; s < per_seed.size(); ++s) {
      const SplitMetrics* m = find_row(per_seed[s], row0.task, row0.split);
      if (!m)
        throw std::invalid_argument("aggregate_seeds: seed " + std::to_string(s) + " has no " +
                                    std::string(harness::to_string(row0.task)) + "/" +
                                    std::string(to_string(row0.split)) + " row");
      sr.push_back(m->success_rate);
      scd.push_back(m->scd);
      err.push_back(m->error_mean);
    }
    out.push_back({row0.task, row0.split, mean_ci(sr), mean_ci(scd), mean_ci(err)});
  }
  return out;
}

IqmCI success_rate_iqm(const std::vector<std::vector<SplitMetrics>>& per_seed, Split split,
                       Rng& rng, int reps) {
  if (per_seed.empty()) throw std::invalid_argument("success_rate_iqm: no seeds");
  std::vector<std::vector<double>> scores;  // [task][seed]
  for (const auto& row0 : per_seed[0]) {
    if (row0.split != split) continue;
    std::vector<double> task_scores;
    for (std::size_t s = 0; s < per_seed.size(); ++s) {
      const SplitMetrics* m = find_row(per_seed[s], row0.task, split);
      if (!m)
        throw std::invalid_argument("success_rate_iqm: seed " + std::to_string(s) + " has no " +
                                    std::string(harness::to_string(row0.task)) + " row");
      task_scores.push_back(m->success_rate);
    }
    scores.push_back(std::move(task_scores));
  }
  return iqm_stratified_bootstrap(scores, rng, reps);
}

}  // namespace gear::metrics
