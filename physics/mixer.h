// X-layout mixer: collective thrust and body torque -> four motor thrusts in [0, f_max].
//
// Motor layout (body frame x forward, y left, z up), arm a = diagonal / (2 sqrt 2) per axis:
//   0 front-left (+a, +a)   yaw -k      1 rear-left  (-a, +a)   yaw +k
//   2 rear-right (-a, -a)   yaw -k      3 front-right(+a, -a)   yaw +k
// so tau_x = a (f0 + f1 - f2 - f3), tau_y = a (-f0 + f1 + f2 - f3),
//    tau_z = k (-f0 + f1 - f2 + f3)  (spin directions alternate around the frame).
//
// Saturation policy (when the request does not fit in [0, f_max]^4):
//   1. collective thrust is kept (clipped to [0, 4 f_max] only);
//   2. the roll/pitch torque is scaled down as a vector (direction kept) until it fits;
//   3. yaw gets whatever authority is left, scaled the same way.
// Roll/pitch go before yaw because attitude errors about x/y tilt the thrust vector, while
// a yaw error does not. Both torque patterns sum to zero, so each step keeps the collective.
#pragma once
#include <Eigen/Core>
#include <algorithm>

#include "physics/quad_params.h"

namespace gear::physics {

class Mixer {
 public:
  Mixer() = default;
  explicit Mixer(const Dynamics& dynamics);

  // motor thrusts (N) for collective f_sum_n (N) and body torque tau_b (N·m); inline: it
  // runs once per body and substep
  Eigen::Vector4d mix(double f_sum_n, const Eigen::Vector3d& tau_b) const {
    const double base = 0.25 * std::clamp(f_sum_n, 0.0, 4.0 * f_max_n_);
    const double ux = tau_b.x() * inv_4arm_, uy = tau_b.y() * inv_4arm_;
    const double uz = tau_b.z() * inv_4yaw_;
    // roll/pitch pattern (r0, r1, -r0, -r1) and yaw pattern (-y, y, -y, y), see the table above
    const double r0 = ux - uy, r1 = ux + uy;
    const double rp[4] = {r0, r1, -r0, -r1};
    const double yw[4] = {-uz, uz, -uz, uz};
    // fast path: the request fits as it is
    Eigen::Vector4d f;
    bool fits = true;
    for (int i = 0; i < 4; ++i) {
      f[i] = base + rp[i] + yw[i];
      fits &= f[i] >= 0.0 && f[i] <= f_max_n_;
    }
    if (fits) return f;
    double b[4] = {base, base, base, base};
    const double l_rp = max_scale(b, rp, f_max_n_);
    for (int i = 0; i < 4; ++i) b[i] += l_rp * rp[i];
    const double l_y = max_scale(b, yw, f_max_n_);
    for (int i = 0; i < 4; ++i) f[i] = std::clamp(b[i] + l_y * yw[i], 0.0, f_max_n_);  // rounding
    return f;
  }
  // body torque (N·m) produced by motor thrusts f_n (the allocation matrix)
  Eigen::Vector3d torque_b(const Eigen::Vector4d& f) const {
    return {arm_m_ * (f[0] + f[1] - f[2] - f[3]), arm_m_ * (-f[0] + f[1] + f[2] - f[3]),
            yaw_m_ * (-f[0] + f[1] - f[2] + f[3])};
  }
  // largest lambda in [0, 1] with 0 <= base_i + lambda d_i <= f_max for every motor
  static double max_scale(const double base[4], const double d[4], double f_max);

  double arm_m() const { return arm_m_; }
  double yaw_moment_m() const { return yaw_m_; }
  double f_max_n() const { return f_max_n_; }

 private:
  double arm_m_ = 0.0;    // per-axis lever arm (m)
  double yaw_m_ = 0.0;    // yaw torque per newton of thrust (m)
  double f_max_n_ = 0.0;  // per motor (N)
  double inv_4arm_ = 0.0, inv_4yaw_ = 0.0;
};

}  // namespace gear::physics
