// The one Agent implementation (policies/agent.h), shared by agent.cpp (inference and
// training) and agent_json.cpp (save/load). Tests include it to reach the parameter
// layout. Parameters of the whole agent live in one flat float vector
// θ = [actor | critic | log-std], which Adam, clipping and the file format see as one.
#pragma once
#include <memory>
#include <mutex>
#include <vector>

#include "policies/adam.h"
#include "policies/agent.h"
#include "policies/normalizer.h"
#include "policies/variants.h"

namespace gear::policies {

class AgentImpl final : public Agent {
 public:
  AgentImpl(const VariantSpec& spec, const AgentConfig& config);
  // fresh parameters from the seed
  void initialize(std::uint64_t seed);

  const std::string& variant() const override { return spec_.name; }
  const AgentConfig& config() const override { return config_; }
  void set_mirror(bool on) override { config_.mirror = on; }
  void act_mean(const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                Eigen::Ref<Eigen::MatrixXf> mean) const override;
  void value(const Eigen::Ref<const Eigen::MatrixXf>& critic_obs,
             const Eigen::Ref<const Eigen::VectorXi>& task,
             Eigen::Ref<Eigen::VectorXf> value) const override;
  Eigen::VectorXf log_std() const override;
  std::unique_ptr<harness::Policy> as_policy() const override;
  Graph actor_graph() const override;

  std::unique_ptr<Workspace> make_workspace() const override;
  void zero_grad(Workspace& ws) const override;
  void forward_train(Workspace& ws, const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                     const Eigen::Ref<const Eigen::MatrixXf>& critic_obs,
                     const Eigen::Ref<const Eigen::VectorXi>& task, Eigen::MatrixXf& mean,
                     Eigen::VectorXf& value) const override;
  void backward_train(Workspace& ws, const Eigen::Ref<const Eigen::MatrixXf>& d_mean,
                      const Eigen::Ref<const Eigen::VectorXf>& d_value,
                      const Eigen::Ref<const Eigen::VectorXf>& d_log_std) const override;
  double apply_gradients(const std::vector<Workspace*>& ws, double learning_rate,
                         double max_grad_norm,
                         const std::function<void(Eigen::VectorXf&)>& reduce = nullptr) override;
  void floor_log_std(const Eigen::Ref<const Eigen::VectorXf>& min_log_std) override;
  void update_normalizer(const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                         const Eigen::Ref<const Eigen::MatrixXf>& critic_obs) override;
  void save(const std::string& path) const override;

  // --- internals (save/load, tests) ---
  const VariantSpec& spec() const { return spec_; }
  const Network<float>& actor_net() const { return *nets_->actor; }
  const Network<float>& critic_net() const { return *nets_->critic; }
  const GaussianHead& head() const { return nets_->head; }
  int actor_offset() const { return 0; }
  int critic_offset() const { return nets_->actor->param_count(); }
  int log_std_offset() const { return nets_->head.offset; }
  Eigen::VectorXf& theta() { return theta_; }
  const Eigen::VectorXf& theta() const { return theta_; }
  Normalizer& actor_normalizer() { return actor_norm_; }
  Normalizer& critic_normalizer() { return critic_norm_; }
  const Normalizer& actor_normalizer() const { return actor_norm_; }
  const Normalizer& critic_normalizer() const { return critic_norm_; }
  Adam& adam() { return adam_; }
  const Adam& adam() const { return adam_; }
  // the gradient accumulated in a workspace (same layout as θ)
  static const Eigen::VectorXf& workspace_grad(const Workspace& ws);

 private:
  struct InferCache;
  struct CachePool;
  std::unique_ptr<InferCache> acquire() const;
  void release(std::unique_ptr<InferCache> c) const;

  VariantSpec spec_;
  AgentConfig config_;
  std::shared_ptr<const NetworkPair<float>> nets_;  // immutable, shared with policy snapshots
  Normalizer actor_norm_, critic_norm_;
  Eigen::VectorXf theta_;
  Adam adam_;
  Eigen::VectorXf grad_sum_;  // apply_gradients scratch
  std::shared_ptr<CachePool> pool_;
};

// index of the active one-hot entry of each column of raw actor observations
void task_from_actor_obs(const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                         Eigen::VectorXi& task);

}  // namespace gear::policies
