// A freshly built agent of any variant with every parameter perturbed (so FiLM and IFiLM,
// whose output layers start at zero, are far from the identity) and normaliser statistics
// from real-looking observations: what the export tests compare against, where no
// trained policy of the variant exists.
#pragma once
#include <memory>
#include <string>

#include "physics/rng.h"
#include "policies/agent_impl.h"

namespace gear::policies {

inline std::unique_ptr<AgentImpl> perturbed_agent(const std::string& variant, bool mirror,
                                                  const Eigen::MatrixXf& actor_obs,
                                                  std::uint64_t seed) {
  AgentConfig c;
  c.mirror = mirror;
  auto base = make_agent(variant, c, seed);
  std::unique_ptr<AgentImpl> a(static_cast<AgentImpl*>(base.release()));
  Rng rng(seed + 1000);
  for (Eigen::Index i = 0; i < a->theta().size(); ++i)
    a->theta()(i) += static_cast<float>(0.05 * rng.normal());
  Eigen::MatrixXf critic = Eigen::MatrixXf::Zero(harness::obs::kCriticDim, actor_obs.cols());
  critic.topRows(harness::obs::kActorDim) = actor_obs;
  a->update_normalizer(actor_obs, critic);
  return a;
}

}  // namespace gear::policies
