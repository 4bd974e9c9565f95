// Adam (Kingma & Ba) over one flat float parameter vector, with bias correction, and the
// global gradient-norm clipping PPO uses. The moments and step count are part of a saved
// agent so training resumes exactly.
#pragma once
#include <Eigen/Core>
#include <cstdint>

namespace gear::policies {

struct AdamConfig {
  double beta1 = 0.9;    // first-moment decay
  double beta2 = 0.999;  // second-moment decay
  double eps = 1e-8;     // added to sqrt(v̂)
};

class Adam {
 public:
  Adam() = default;
  Adam(int size, AdamConfig config = {});
  // θ ← θ − lr · m̂ / (sqrt(v̂) + eps)
  void step(Eigen::Ref<Eigen::VectorXf> theta, const Eigen::Ref<const Eigen::VectorXf>& grad,
            double learning_rate);
  const AdamConfig& config() const { return config_; }
  std::int64_t steps() const { return t_; }
  Eigen::VectorXf& m() { return m_; }
  Eigen::VectorXf& v() { return v_; }
  const Eigen::VectorXf& m() const { return m_; }
  const Eigen::VectorXf& v() const { return v_; }
  void set_steps(std::int64_t t) { t_ = t; }

 private:
  AdamConfig config_;
  Eigen::VectorXf m_, v_;
  std::int64_t t_ = 0;
};

// scales grad so that its L2 norm is at most max_norm (≤ 0: no clipping); returns the
// norm before clipping (computed in double)
double clip_grad_norm(Eigen::Ref<Eigen::VectorXf> grad, double max_norm);

}  // namespace gear::policies
