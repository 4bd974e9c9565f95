// Wilson score interval for a binomial proportion (success rates, SPEC §8). Preferred
// over the normal approximation because it stays inside [0, 1] and behaves at 0 % / 100 %.
#pragma once

namespace gear::metrics {

struct Interval {
  double lo = 0, hi = 1;
};

// two-sided 95 % normal quantile, Φ⁻¹(0.975)
inline constexpr double kZ95 = 1.959963984540054;

// interval for `successes` out of `trials`; trials == 0 gives [0, 1] (no information).
// Throws std::invalid_argument when successes is outside [0, trials] or z <= 0.
Interval wilson_interval(long long successes, long long trials, double z = kZ95);

}  // namespace gear::metrics
