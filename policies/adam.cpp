// Adam and gradient clipping (see adam.h).
#include "policies/adam.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gear::policies {

Adam::Adam(int size, AdamConfig config) : config_(config) {
  m_.setZero(size);
  v_.setZero(size);
}

void Adam::step(Eigen::Ref<Eigen::VectorXf> theta, const Eigen::Ref<const Eigen::VectorXf>& grad,
                double learning_rate) {
  if (theta.size() != m_.size() || grad.size() != m_.size())
    throw std::invalid_argument("Adam::step: " + std::to_string(theta.size()) + " parameters, " +
                                std::to_string(grad.size()) + " gradients, optimiser has " +
                                std::to_string(m_.size()));
  ++t_;
  const float b1 = static_cast<float>(config_.beta1), b2 = static_cast<float>(config_.beta2);
  const double c1 = 1.0 - std::pow(config_.beta1, static_cast<double>(t_));
  const double c2 = 1.0 - std::pow(config_.beta2, static_cast<double>(t_));
  m_ = b1 * m_ + (1.0f - b1) * grad;
  v_ = b2 * v_ + (1.0f - b2) * grad.cwiseAbs2();
  // lr·m̂/(sqrt(v̂)+eps) = (lr/c1)·m / (sqrt(v)/sqrt(c2) + eps)
  const float a = static_cast<float>(learning_rate / c1);
  const float inv_sc2 = static_cast<float>(1.0 / std::sqrt(c2));
  const float eps = static_cast<float>(config_.eps);
  theta.array() -= a * m_.array() / (v_.array().sqrt() * inv_sc2 + eps);
}

double clip_grad_norm(Eigen::Ref<Eigen::VectorXf> grad, double max_norm) {
  const double norm = std::sqrt(grad.cast<double>().squaredNorm());
  if (max_norm > 0 && norm > max_norm) grad *= static_cast<float>(max_norm / norm);
  return norm;
}

}  // namespace gear::policies
