// An agent = actor + critic of one ablation variant (SPEC §6), its observation
// normaliser, its optimiser state, and save/load. This is the contract between the
// networks (layers, variants) and the PPO trainer.
//
// Shapes: actor obs kActorDim × B, critic obs kCriticDim × B (raw, un-normalised; the
// agent normalises), actions kActionDim × B (Gaussian mean, unbounded; the env clips to
// [-1, 1]), values B, task index per column in [0, kTaskCount).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "harness/policy.h"
#include "policies/graph.h"

namespace gear::policies {

// architecture sizes; every variant reads what applies to it
struct AgentConfig {
  int hidden = 128;             // width of each hidden layer (MLP: features; EMLP: fields
                                // are split into ρ₀ and ρ₁ channels of this total width)
  int layers = 2;               // hidden layers in actor and critic
  int film_hidden = 64;         // FiLM generator width
  double init_log_std = -0.5;   // initial state-independent log-std of the Gaussian head
  bool mirror = false;          // reflection canonicalisation of the actor (below)
};

// the largest sizes an agent file may declare (checked before anything is allocated)
inline constexpr int kMaxAgentWidth = 4096;  // hidden and film_hidden
inline constexpr int kMaxAgentLayers = 16;

// Reflection canonicalisation (AgentConfig::mirror, docs/networks.md): a Roll or Rotate
// column whose command scalar is negative (−N, −v) is reflected through the body x-z plane
// (y → −y) before the actor's normaliser and network see it, and the actor's mean is
// reflected back, so π(M o) = M π(o) exactly for scalars ≠ 0 and the network only meets
// scalars ≥ 0 (at a Roll's n = 0 the two sides join without a constraint: docs/networks.md).
// The critic sees the raw observation. On the actor observation M flips the y part of
// p_rel and v_rel, the x and z parts of ω_rel, R_rel(i,j) by s_i s_j with s = (1, −1, 1),
// ω_x and ω_z of the previous action, and the scalar; on the action, ω_x and ω_z.
const Eigen::VectorXf& mirror_actor_signs();   // kActorDim entries of ±1
const Eigen::VectorXf& mirror_action_signs();  // kActionDim entries of ±1

struct VariantInfo {
  std::string name;
  std::string description;  // one line
  bool in_paper;            // a Table I row
};
// the ten Table I variants first, then extras
const std::vector<VariantInfo>& variants();

class Agent {
 public:
  virtual ~Agent() = default;
  virtual const std::string& variant() const = 0;
  virtual const AgentConfig& config() const = 0;
  // switch the reflection canonicalisation (a fine-tune may start from a policy trained
  // without it; the weights do not depend on it)
  virtual void set_mirror(bool on) = 0;

  // --- inference (const, thread-safe) ---
  virtual void act_mean(const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                        Eigen::Ref<Eigen::MatrixXf> mean) const = 0;
  virtual void value(const Eigen::Ref<const Eigen::MatrixXf>& critic_obs,
                     const Eigen::Ref<const Eigen::VectorXi>& task,
                     Eigen::Ref<Eigen::VectorXf> value) const = 0;
  virtual Eigen::VectorXf log_std() const = 0;
  // deterministic policy (mean, clipped to [-1, 1]) for harness/ evaluation
  virtual std::unique_ptr<harness::Policy> as_policy() const = 0;
  // act_mean for one raw actor observation as an inference graph (canonicalisation,
  // normaliser, network, reflection back; no clipping): what gear export writes
  virtual Graph actor_graph() const = 0;

  // --- training ---
  // per-thread caches and gradient buffers; one per worker thread
  struct Workspace {
    virtual ~Workspace() = default;
  };
  virtual std::unique_ptr<Workspace> make_workspace() const = 0;
  virtual void zero_grad(Workspace& ws) const = 0;
  // forward with caches in ws (normalises with the current, frozen statistics)
  virtual void forward_train(Workspace& ws, const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                             const Eigen::Ref<const Eigen::MatrixXf>& critic_obs,
                             const Eigen::Ref<const Eigen::VectorXi>& task,
                             Eigen::MatrixXf& mean, Eigen::VectorXf& value) const = 0;
  // accumulate gradients of the loss w.r.t. parameters, given dL/dmean (kActionDim × B),
  // dL/dvalue (B) and dL/dlog_std (kActionDim), into ws
  virtual void backward_train(Workspace& ws, const Eigen::Ref<const Eigen::MatrixXf>& d_mean,
                              const Eigen::Ref<const Eigen::VectorXf>& d_value,
                              const Eigen::Ref<const Eigen::VectorXf>& d_log_std) const = 0;
  // sum the workspaces' gradients, clip the global norm, one Adam step; returns the
  // pre-clip gradient norm
  // reduce, when given, is applied to the summed gradient before clipping (data-parallel
  // training sums it over MPI ranks there)
  virtual double apply_gradients(const std::vector<Workspace*>& ws, double learning_rate,
                                 double max_grad_norm,
                                 const std::function<void(Eigen::VectorXf&)>& reduce = nullptr) = 0;
  // raises each action's log-std parameter to at least min_log_std (kActionDim; a
  // parameter shared by two actions takes the larger floor): a projection after the
  // optimiser step, the trainer's ppo.min_action_std; the optimiser's moments are kept
  virtual void floor_log_std(const Eigen::Ref<const Eigen::VectorXf>& min_log_std) = 0;
  // running mean/std from a batch of raw observations (SPEC §4: ρ₁ pairs keep zero mean
  // and one shared scale)
  virtual void update_normalizer(const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                                 const Eigen::Ref<const Eigen::MatrixXf>& critic_obs) = 0;

  // --- persistence: variant, layout, normaliser, weights, optimiser, format version ---
  virtual void save(const std::string& path) const = 0;
};

// builds the named variant; throws std::invalid_argument listing the valid names
std::unique_ptr<Agent> make_agent(const std::string& variant, const AgentConfig& config,
                                  std::uint64_t seed);
// loads a saved agent; throws std::runtime_error naming the file and the field at fault
// (wrong format version, unknown variant, shape mismatch, corrupt data)
std::unique_ptr<Agent> load_agent(const std::string& path);
// as load_agent, and also refuses a file whose variant is not expected_variant
std::unique_ptr<Agent> load_agent(const std::string& path, const std::string& expected_variant);

}  // namespace gear::policies
