// X-layout mixer with collective-first saturation (policy and layout documented in mixer.h).
#include "physics/mixer.h"

#include <cmath>

namespace gear::physics {

Mixer::Mixer(const Dynamics& dynamics)
    : arm_m_(dynamics.diagonal_m / (2.0 * std::sqrt(2.0))),
      yaw_m_(dynamics.yaw_moment_m),
      f_max_n_(dynamics.motor_f_max_n),
      inv_4arm_(1.0 / (4.0 * arm_m_)),
      inv_4yaw_(1.0 / (4.0 * yaw_m_)) {}

double Mixer::max_scale(const double base[4], const double d[4], double f_max) {
  double lambda = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (d[i] > 0.0)
      lambda = std::min(lambda, (f_max - base[i]) / d[i]);
    else if (d[i] < 0.0)
      lambda = std::min(lambda, base[i] / -d[i]);
  }
  return std::max(lambda, 0.0);
}

}  // namespace gear::physics
