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

  // Memory within an episode (the geometric controller's integral action): a policy that
  // keeps memory_dim() > 0 numbers per env gets them through act_with_memory, a
  // memory_dim() × B block that the runner zeroes at each env's episode start and keeps
  // between steps. act() alone is the memoryless law. The networks have none.
  virtual int memory_dim() const { return 0; }
  virtual void act_with_memory(const Eigen::Ref<const Eigen::MatrixXf>& obs,
                               Eigen::Ref<Eigen::MatrixXf> memory,
                               Eigen::Ref<Eigen::MatrixXf> action) const {
    (void)memory;
    act(obs, action);
  }
};

}  // namespace gear::harness
