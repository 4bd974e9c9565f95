// The one interface every controller flies through: normalised observation in,
// normalised action in [-1, 1]^4 out (harness/observation.h for the layouts).
// The geometric controller and every trained network implement it.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>

namespace gear::harness {

class Policy {
 public:
  virtual ~Policy() = default;
  // short identifier written into reports ("geometric", a variant name, ...)
  virtual std::string name() const = 0;
  // obs: kActorDim × B (columns are envs); action: kActionDim × B, deterministic
  virtual void act(const Eigen::Ref<const Eigen::MatrixXf>& obs,
                   Eigen::Ref<Eigen::MatrixXf> action) const = 0;
};

}  // namespace gear::harness
