// Gust processes of physics/disturbance.h.
#include "physics/disturbance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gear::physics {

GustProcess::GustProcess(const WindSpec& w, double dt) : model_(w.gusts), mean_(w.mean_w), rng_(w.seed) {
  if (!w.mean_w.allFinite()) throw std::invalid_argument("wind: mean velocity is not finite");
  if (model_ == GustModel::none) return;
  if (!(std::isfinite(w.sigma_m_s) && w.sigma_m_s >= 0))
    throw std::invalid_argument("wind: gust intensity must be finite and >= 0");
  sigma_ = w.sigma_m_s;
  const double horiz = std::hypot(w.mean_w.x(), w.mean_w.y());
  double T = w.tau_s;
  if (model_ == GustModel::dryden) {
    const double V = std::max(w.mean_w.norm(), 1.0);
    T = w.length_m / V;
    if (horiz > 1e-9) {
      const Eigen::Vector3d u(w.mean_w.x() / horiz, w.mean_w.y() / horiz, 0);
      frame_.col(0) = u;
      frame_.col(1) = Eigen::Vector3d(-u.y(), u.x(), 0);
      frame_.col(2) = Eigen::Vector3d::UnitZ();
    }
  }
  if (!(std::isfinite(T) && T > 0)) throw std::invalid_argument("wind: gust time scale must be > 0");
  a_ = std::exp(-dt / T);
  b_ = std::sqrt(1 - a_ * a_);
  if (model_ == GustModel::dryden) {
    // stationary covariance of (x1, x2) for x1' = a x1 + b n, x2' = a x2 + (1 - a) x1
    const double a = a_;
    const double p11 = 1, p12 = a / (1 + a);
    const double p22 = ((1 - a) * (1 - a) + 2 * a * (1 - a) * p12) / (1 - a * a);
    const double s3 = std::sqrt(3.0);
    const double var = 3 * p11 + 2 * s3 * (1 - s3) * p12 + (1 - s3) * (1 - s3) * p22;
    c_ = 1 / std::sqrt(var);
  }
  // start in the stationary distribution
  for (int k = 0; k < 3; ++k) x1_[k] = normal();
  if (model_ == GustModel::dryden) {
    // x2 | x1 for the stationary joint normal
    const double a = a_, p12 = a / (1 + a);
    const double p22 = ((1 - a) * (1 - a) + 2 * a * (1 - a) * p12) / (1 - a * a);
    for (int k = 1; k < 3; ++k) x2_[k] = p12 * x1_[k] + std::sqrt(std::max(0.0, p22 - p12 * p12)) * normal();
  }
}

double GustProcess::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, q;
  do {
    u = 2 * rng_.uniform() - 1;
    v = 2 * rng_.uniform() - 1;
    q = u * u + v * v;
  } while (q >= 1 || q == 0);
  const double f = std::sqrt(-2 * std::log(q) / q);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

Eigen::Vector3d GustProcess::step() {
  if (model_ == GustModel::none) return Eigen::Vector3d::Zero();
  if (model_ == GustModel::ou) {
    for (int k = 0; k < 3; ++k) x1_[k] = a_ * x1_[k] + b_ * normal();
    return sigma_ * x1_;
  }
  // dryden: u first order, v and w second order (in the mean-wind frame)
  Eigen::Vector3d g;
  for (int k = 0; k < 3; ++k) {
    const double x1 = x1_[k];
    x1_[k] = a_ * x1 + b_ * normal();
    if (k == 0) {
      g[k] = x1_[k];
    } else {
      x2_[k] = a_ * x2_[k] + (1 - a_) * x1;
      g[k] = c_ * (std::sqrt(3.0) * x1_[k] + (1 - std::sqrt(3.0)) * x2_[k]);
    }
  }
  return sigma_ * (frame_ * g);
}

}  // namespace gear::physics
