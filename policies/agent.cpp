// Agent: variant networks + normalisers + Adam behind policies/agent.h.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "harness/command.h"
#include "harness/observation.h"
#include "policies/agent_impl.h"

namespace gear::policies {

namespace obs = harness::obs;

namespace {

void check_shape(const char* where, const char* what, Eigen::Index rows, Eigen::Index cols,
                 Eigen::Index want_rows, Eigen::Index want_cols) {
  if (rows != want_rows || cols != want_cols)
    throw std::invalid_argument(std::string(where) + ": " + what + " is " +
                                std::to_string(rows) + "x" + std::to_string(cols) +
                                ", expected " + std::to_string(want_rows) + "x" +
                                std::to_string(want_cols));
}

// what the actor's normaliser and network see (AgentConfig::mirror): actor_obs itself, or
// a copy in scratch whose Roll / Rotate columns with a scalar < 0 (the tasks whose scalar
// changes sign under the reflection) are reflected. flip marks those columns and is left
// empty when none is, so the mirror-off path does no extra work.
Eigen::Ref<const Eigen::MatrixXf> canonical(bool mirror, const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                                            Mat<float>& scratch, std::vector<char>& flip) {
  flip.clear();
  if (!mirror) return actor_obs;
  const Eigen::Index B = actor_obs.cols();
  for (Eigen::Index b = 0; b < B; ++b) {
    if (!graph_reflected(actor_obs.col(b).data())) continue;
    if (flip.empty()) {
      flip.assign(static_cast<size_t>(B), 0);
      scratch = actor_obs;
    }
    flip[b] = 1;
    scratch.col(b).array() *= mirror_actor_signs().array();
  }
  if (flip.empty()) return actor_obs;
  return scratch;
}

// reflects the action-space columns that canonical() reflected (none when flip is empty)
void reflect_columns(const std::vector<char>& flip, Eigen::Ref<Eigen::MatrixXf> action) {
  if (flip.empty()) return;
  const Eigen::VectorXf& m = mirror_action_signs();
  for (Eigen::Index b = 0; b < action.cols(); ++b)
    if (flip[b]) action.col(b).array() *= m.array();
}

struct TrainWorkspace final : Agent::Workspace {
  Mat<float> actor_reflected, actor_in, critic_in, value_row, d_mean;
  std::vector<char> flip;  // columns reflected by the canonicalisation
  Eigen::VectorXi actor_task, critic_task;
  std::unique_ptr<Network<float>::Cache> actor_cache, critic_cache;
  Eigen::VectorXf grad;
  Eigen::Index batch = -1;  // columns of the last forward_train, -1 before one
};

TrainWorkspace& as_train(Agent::Workspace& ws) {
  auto* t = dynamic_cast<TrainWorkspace*>(&ws);
  if (!t) throw std::invalid_argument("Agent: workspace was not made by this agent type");
  return *t;
}

}  // namespace

const Eigen::VectorXf& mirror_actor_signs() {
  static const Eigen::VectorXf m = [] {
    Eigen::VectorXf v = Eigen::VectorXf::Ones(obs::kActorDim);
    const float s[3] = {1, -1, 1};                     // polar vectors: y → −y
    for (int i = 0; i < 3; ++i) {
      v(obs::kPRel + i) = s[i];
      v(obs::kVRel + i) = s[i];
      v(obs::kOmegaRel + i) = -s[i];                   // ω is axial: x, z flip
      for (int j = 0; j < 3; ++j) v(obs::kRRel + 3 * j + i) = s[i] * s[j];  // M R M
    }
    v.segment(obs::kPrevAction, obs::kActionDim) = mirror_action_signs();
    v(obs::kCmdScalar) = -1;
    return v;
  }();
  return m;
}

const Eigen::VectorXf& mirror_action_signs() {
  static const Eigen::VectorXf m = (Eigen::VectorXf(obs::kActionDim) << 1, -1, 1, -1).finished();
  return m;
}

struct AgentImpl::InferCache {
  Mat<float> reflected, in, out;
  std::vector<char> flip;
  Eigen::VectorXi task;
  std::unique_ptr<Network<float>::Cache> actor, critic;
};

struct AgentImpl::CachePool {
  std::mutex mu;
  std::vector<std::unique_ptr<InferCache>> free;
};

void task_from_actor_obs(const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                         Eigen::VectorXi& task) {
  task.resize(actor_obs.cols());
  for (Eigen::Index b = 0; b < actor_obs.cols(); ++b) {
    Eigen::Index k = 0;
    actor_obs.col(b).segment(obs::kCmd, harness::kTaskCount).maxCoeff(&k);
    task(b) = static_cast<int>(k);
  }
}

AgentImpl::AgentImpl(const VariantSpec& spec, const AgentConfig& config)
    : spec_(spec),
      config_(config),
      actor_norm_(obs::kActorDim, observation_pairs(spec)),
      critic_norm_(obs::kCriticDim, observation_pairs(spec)),
      pool_(std::make_shared<CachePool>()) {
  auto nets = std::make_shared<NetworkPair<float>>(build_networks<float>(spec, config));
  nets->head.offset = nets->actor->param_count() + nets->critic->param_count();
  const int total = nets->head.offset + nets->head.params;
  nets_ = nets;
  theta_.setZero(total);
  adam_ = Adam(total);
  grad_sum_.setZero(total);
}

void AgentImpl::initialize(std::uint64_t seed) {
  Rng rng(seed);
  nets_->actor->init(theta_.data() + actor_offset(), rng);
  nets_->critic->init(theta_.data() + critic_offset(), rng);
  theta_.segment(log_std_offset(), nets_->head.params).setConstant(
      static_cast<float>(config_.init_log_std));
}

std::unique_ptr<AgentImpl::InferCache> AgentImpl::acquire() const {
  {
    std::lock_guard<std::mutex> lock(pool_->mu);
    if (!pool_->free.empty()) {
      auto c = std::move(pool_->free.back());
      pool_->free.pop_back();
      return c;
    }
  }
  auto c = std::make_unique<InferCache>();
  c->actor = nets_->actor->make_cache();
  c->critic = nets_->critic->make_cache();
  return c;
}

void AgentImpl::release(std::unique_ptr<InferCache> c) const {
  std::lock_guard<std::mutex> lock(pool_->mu);
  pool_->free.push_back(std::move(c));
}

void AgentImpl::act_mean(const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                         Eigen::Ref<Eigen::MatrixXf> mean) const {
  check_shape("Agent::act_mean", "actor_obs", actor_obs.rows(), actor_obs.cols(), obs::kActorDim,
              actor_obs.cols());
  check_shape("Agent::act_mean", "mean", mean.rows(), mean.cols(), obs::kActionDim,
              actor_obs.cols());
  auto c = acquire();
  task_from_actor_obs(actor_obs, c->task);
  actor_norm_.apply(canonical(config_.mirror, actor_obs, c->reflected, c->flip), c->in);
  nets_->actor->forward(theta_.data() + actor_offset(), c->in, c->task, *c->actor, mean);
  reflect_columns(c->flip, mean);
  release(std::move(c));
}

void AgentImpl::value(const Eigen::Ref<const Eigen::MatrixXf>& critic_obs,
                      const Eigen::Ref<const Eigen::VectorXi>& task,
                      Eigen::Ref<Eigen::VectorXf> value) const {
  const Eigen::Index B = critic_obs.cols();
  check_shape("Agent::value", "critic_obs", critic_obs.rows(), B, obs::kCriticDim, B);
  check_shape("Agent::value", "task", task.size(), 1, B, 1);
  check_shape("Agent::value", "value", value.size(), 1, B, 1);
  auto c = acquire();
  critic_norm_.apply(critic_obs, c->in);
  c->out.resize(1, B);
  nets_->critic->forward(theta_.data() + critic_offset(), c->in, task, *c->critic, c->out);
  value = c->out.row(0).transpose();
  release(std::move(c));
}

Graph AgentImpl::actor_graph() const {
  Graph g(obs::kActorDim);
  int x = 0;
  if (config_.mirror) x = g.mirror(x, mirror_actor_signs());
  x = actor_norm_.trace(g, x);
  x = nets_->actor->trace(theta_.data() + actor_offset(), g, x);
  if (config_.mirror) x = g.mirror(x, mirror_action_signs());
  g.set_output(x);
  return g;
}

Eigen::VectorXf AgentImpl::log_std() const {
  Vec<float> out;
  nets_->head.log_std(theta_.data(), out);
  return out;
}

namespace {
// deterministic policy over a snapshot of the agent: mean clipped to [-1, 1]
class AgentPolicy final : public harness::Policy {
 public:
  explicit AgentPolicy(std::unique_ptr<AgentImpl> agent) : agent_(std::move(agent)) {}
  std::string name() const override { return agent_->variant(); }
  void act(const Eigen::Ref<const Eigen::MatrixXf>& o,
           Eigen::Ref<Eigen::MatrixXf> action) const override {
    agent_->act_mean(o, action);
    action = action.cwiseMax(-1.0f).cwiseMin(1.0f);
  }

 private:
  std::unique_ptr<AgentImpl> agent_;
};
}  // namespace

std::unique_ptr<harness::Policy> AgentImpl::as_policy() const {
  auto copy = std::make_unique<AgentImpl>(*this);
  copy->adam_ = Adam();  // the optimiser state is not needed to fly
  copy->grad_sum_.resize(0);
  copy->pool_ = std::make_shared<CachePool>();
  return std::make_unique<AgentPolicy>(std::move(copy));
}

std::unique_ptr<Agent::Workspace> AgentImpl::make_workspace() const {
  auto ws = std::make_unique<TrainWorkspace>();
  ws->actor_cache = nets_->actor->make_cache();
  ws->critic_cache = nets_->critic->make_cache();
  ws->grad.setZero(theta_.size());
  return ws;
}

void AgentImpl::zero_grad(Workspace& ws) const { as_train(ws).grad.setZero(theta_.size()); }

void AgentImpl::forward_train(Workspace& w, const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                              const Eigen::Ref<const Eigen::MatrixXf>& critic_obs,
                              const Eigen::Ref<const Eigen::VectorXi>& task,
                              Eigen::MatrixXf& mean, Eigen::VectorXf& value) const {
  auto& ws = as_train(w);
  const Eigen::Index B = actor_obs.cols();
  check_shape("Agent::forward_train", "actor_obs", actor_obs.rows(), B, obs::kActorDim, B);
  check_shape("Agent::forward_train", "critic_obs", critic_obs.rows(), critic_obs.cols(),
              obs::kCriticDim, B);
  check_shape("Agent::forward_train", "task", task.size(), 1, B, 1);
  actor_norm_.apply(canonical(config_.mirror, actor_obs, ws.actor_reflected, ws.flip), ws.actor_in);
  critic_norm_.apply(critic_obs, ws.critic_in);
  task_from_actor_obs(actor_obs, ws.actor_task);
  ws.critic_task = task;
  mean.resize(obs::kActionDim, B);
  value.resize(B);
  nets_->actor->forward(theta_.data() + actor_offset(), ws.actor_in, ws.actor_task,
                        *ws.actor_cache, mean);
  reflect_columns(ws.flip, mean);
  Eigen::Map<Mat<float>> value_row(value.data(), 1, B);
  nets_->critic->forward(theta_.data() + critic_offset(), ws.critic_in, ws.critic_task,
                         *ws.critic_cache, value_row);
  ws.batch = B;
}

void AgentImpl::backward_train(Workspace& w, const Eigen::Ref<const Eigen::MatrixXf>& d_mean,
                               const Eigen::Ref<const Eigen::VectorXf>& d_value,
                               const Eigen::Ref<const Eigen::VectorXf>& d_log_std) const {
  auto& ws = as_train(w);
  if (ws.batch < 0) throw std::logic_error("Agent::backward_train: no forward_train before");
  const Eigen::Index B = ws.batch;
  check_shape("Agent::backward_train", "d_mean", d_mean.rows(), d_mean.cols(), obs::kActionDim, B);
  check_shape("Agent::backward_train", "d_value", d_value.size(), 1, B, 1);
  check_shape("Agent::backward_train", "d_log_std", d_log_std.size(), 1, obs::kActionDim, 1);
  if (ws.grad.size() != theta_.size()) ws.grad.setZero(theta_.size());
  // the mean is M·net(M o) on reflected columns, so d/d net = M · d/d mean
  if (!ws.flip.empty()) {
    ws.d_mean = d_mean;
    reflect_columns(ws.flip, ws.d_mean);
  }
  const Eigen::Ref<const Eigen::MatrixXf> d_net(
      ws.flip.empty() ? d_mean : Eigen::Ref<const Eigen::MatrixXf>(ws.d_mean));
  nets_->actor->backward(theta_.data() + actor_offset(), d_net, *ws.actor_cache,
                         ws.grad.data() + actor_offset(), nullptr);
  Eigen::Map<const Mat<float>> dv(d_value.data(), 1, B);
  nets_->critic->backward(theta_.data() + critic_offset(), dv, *ws.critic_cache,
                          ws.grad.data() + critic_offset(), nullptr);
  nets_->head.accumulate(d_log_std, ws.grad.data());
}

double AgentImpl::apply_gradients(const std::vector<Workspace*>& ws, double learning_rate,
                                  double max_grad_norm,
                                  const std::function<void(Eigen::VectorXf&)>& reduce) {
  if (ws.empty()) throw std::invalid_argument("Agent::apply_gradients: no workspaces");
  grad_sum_.setZero(theta_.size());
  for (auto* w : ws) {
    if (!w) throw std::invalid_argument("Agent::apply_gradients: null workspace");
    const auto& g = as_train(*w).grad;
    if (g.size() != theta_.size())
      throw std::invalid_argument("Agent::apply_gradients: workspace without gradients");
    grad_sum_ += g;
  }
  if (reduce) reduce(grad_sum_);
  if (!grad_sum_.allFinite())
    throw std::runtime_error("Agent::apply_gradients: non-finite gradient (variant " +
                             spec_.name + ")");
  const double norm = clip_grad_norm(grad_sum_, max_grad_norm);
  adam_.step(theta_, grad_sum_, learning_rate);
  return norm;
}

void AgentImpl::floor_log_std(const Eigen::Ref<const Eigen::VectorXf>& min_log_std) {
  check_shape("Agent::floor_log_std", "min_log_std", min_log_std.size(), 1, obs::kActionDim, 1);
  const auto& map = nets_->head.param_of_action;
  for (std::size_t i = 0; i < map.size(); ++i) {
    float& p = theta_(log_std_offset() + map[i]);
    p = std::max(p, min_log_std(static_cast<Eigen::Index>(i)));
  }
}

void AgentImpl::update_normalizer(const Eigen::Ref<const Eigen::MatrixXf>& actor_obs,
                                  const Eigen::Ref<const Eigen::MatrixXf>& critic_obs) {
  check_shape("Agent::update_normalizer", "actor_obs", actor_obs.rows(), actor_obs.cols(),
              obs::kActorDim, actor_obs.cols());
  check_shape("Agent::update_normalizer", "critic_obs", critic_obs.rows(), critic_obs.cols(),
              obs::kCriticDim, critic_obs.cols());
  Mat<float> scratch;
  std::vector<char> flip;
  actor_norm_.update(canonical(config_.mirror, actor_obs, scratch, flip));  // what the network sees
  critic_norm_.update(critic_obs);
}

const Eigen::VectorXf& AgentImpl::workspace_grad(const Workspace& ws) {
  auto* t = dynamic_cast<const TrainWorkspace*>(&ws);
  if (!t) throw std::invalid_argument("Agent: workspace was not made by this agent type");
  return t->grad;
}

std::unique_ptr<Agent> make_agent(const std::string& variant, const AgentConfig& config,
                                  std::uint64_t seed) {
  auto a = std::make_unique<AgentImpl>(variant_spec(variant), config);
  a->initialize(seed);
  return a;
}

}  // namespace gear::policies
