// First-order motor thrust lag, discretised exactly for a command held over one step:
// f(t + dt) = f_cmd + (f(t) - f_cmd) exp(-dt / tau).
#pragma once
#include <Eigen/Core>
#include <cmath>

namespace gear::physics {

class MotorLag {
 public:
  MotorLag() = default;
  MotorLag(double tau_s, double dt_s) : decay_(std::exp(-dt_s / tau_s)) {}

  Eigen::Vector4d step(const Eigen::Vector4d& f_n, const Eigen::Vector4d& f_cmd_n) const {
    return f_cmd_n + (f_n - f_cmd_n) * decay_;
  }
  double decay() const { return decay_; }

 private:
  double decay_ = 0.0;  // exp(-dt / tau)
};

}  // namespace gear::physics
