// Wilson score interval (Wilson 1927; Newcombe 1998, method 3, no continuity correction).
#include "metrics/wilson.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gear::metrics {

Interval wilson_interval(long long successes, long long trials, double z) {
  if (trials < 0 || successes < 0 || successes > trials)
    throw std::invalid_argument("wilson_interval: successes " + std::to_string(successes) +
                                " must lie in [0, trials = " + std::to_string(trials) + "]");
  if (!(z > 0)) throw std::invalid_argument("wilson_interval: z must be > 0");
  if (trials == 0) return {0.0, 1.0};
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / n;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / n;
  const double centre = (p + z2 / (2 * n)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  // at k = 0 the lower bound is exactly 0 and at k = n the upper exactly 1; rounding
  // would otherwise leave ~1e-17 there (and a 0-of-n baseline could never be matched)
  const double lo = successes == 0 ? 0.0 : std::clamp(centre - half, 0.0, 1.0);
  const double hi = successes == trials ? 1.0 : std::clamp(centre + half, 0.0, 1.0);
  return {lo, hi};
}

}  // namespace gear::metrics
