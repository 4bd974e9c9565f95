// The ablation variants (SPEC §6) as data: backbone, conditioning, critic and action
// symmetry per name, the observation grouping each uses, and the builder that turns a
// variant + AgentConfig into an actor, a critic and a Gaussian head. Templated on the
// scalar so the tests build the very same networks in double.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "policies/agent.h"
#include "policies/networks.h"

namespace gear::policies {

enum class Backbone { mlp, emlp, xing };
enum class Conditioning {
  concat,                // cmd concatenated (MLP) / trivial inputs (EMLP)
  film,                  // FiLM on every hidden layer (MLP)
  film_before_grouping,  // FiLM on the raw state features (EMLP, GEAR)
  ifilm,                 // IFiLM in every EMLP block
  none,                  // Xing: cmd only as an input of the encoders
};
enum class CriticKind { single, multi_head, per_task };

struct VariantSpec {
  std::string name;
  std::string description;
  bool in_paper = true;
  Backbone backbone = Backbone::mlp;
  Conditioning cond = Conditioning::concat;
  CriticKind critic = CriticKind::single;
  bool vector_action = false;  // ω_cmd x-y treated as a ρ₁ pair (input and output)
};

// the ten Table I variants, then the extras
const std::vector<VariantSpec>& variant_specs();
// throws std::invalid_argument listing the valid names
const VariantSpec& variant_spec(const std::string& name);

// ρ₁ pairs of the actor observation (also the first 27 rows of the critic's): p, v, ω
// and the three R_rel columns, plus the previous ω_cmd x-y for vector-action variants
std::vector<PairRows> observation_pairs(const VariantSpec& v);
// ρ₁ pairs of the action (empty unless vector_action)
std::vector<PairRows> action_pairs(const VariantSpec& v);

template <class T>
struct NetworkPair {
  std::unique_ptr<Network<T>> actor;   // kActorDim → kActionDim
  std::unique_ptr<Network<T>> critic;  // kCriticDim (+ task) → 1
  GaussianHead head;                   // log-std parameters (offset left 0)
};
template <class T>
NetworkPair<T> build_networks(const VariantSpec& v, const AgentConfig& config);

}  // namespace gear::policies
