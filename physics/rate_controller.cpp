// Body-rate PID with gyroscopic feed-forward (see rate_controller.h).
#include "physics/rate_controller.h"

namespace gear::physics {

RateController::RateController(const RateControl& gains, const Eigen::Vector3d& inertia_kgm2,
                               double dt_s)
    : kp_(gains.kp_1_s),
      ki_(gains.ki_1_s2),
      kd_(gains.kd),
      inertia_(inertia_kgm2),
      integral_limit_(gains.integral_limit_rad),
      dt_s_(dt_s) {}

void RateController::reset() {
  integral_.setZero();
  omega_prev_.setZero();
  has_prev_ = false;
}

}  // namespace gear::physics
