// Uniform average of saved agents (policies/average.h).
#include "policies/average.h"

#include <stdexcept>

#include "policies/agent_impl.h"

namespace gear::policies {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("agent file '" + path + "': " + what);
}

// the fields that must agree for θ of two files to mean the same weights
void check_same(const AgentImpl& first, const std::string& first_path, const AgentImpl& a,
                const std::string& path) {
  const auto differs = [&](const std::string& field, const std::string& got, const std::string& want) {
    fail(path, "field '" + field + "' is " + got + ", '" + first_path + "' has " + want +
                   " (only agents of one variant and config can be averaged)");
  };
  if (a.variant() != first.variant()) differs("variant", "'" + a.variant() + "'", "'" + first.variant() + "'");
  const AgentConfig& c = a.config();
  const AgentConfig& f = first.config();
  if (c.hidden != f.hidden) differs("config.hidden", std::to_string(c.hidden), std::to_string(f.hidden));
  if (c.layers != f.layers) differs("config.layers", std::to_string(c.layers), std::to_string(f.layers));
  if (c.film_hidden != f.film_hidden)
    differs("config.film_hidden", std::to_string(c.film_hidden), std::to_string(f.film_hidden));
  if (c.mirror != f.mirror)
    differs("config.mirror", c.mirror ? "true" : "false", f.mirror ? "true" : "false");
}

}  // namespace

std::unique_ptr<Agent> average_agents(const std::vector<std::string>& paths) {
  if (paths.empty()) throw std::runtime_error("average: no agent files given");
  std::unique_ptr<Agent> first_owner = load_agent(paths[0]);
  auto& out = static_cast<AgentImpl&>(*first_owner);
  const double k = static_cast<double>(paths.size());
  Eigen::VectorXd theta = out.theta().cast<double>(), m = out.adam().m().cast<double>(),
                  v = out.adam().v().cast<double>();
  const auto norm_sums = [](const Normalizer& n) {
    return std::make_pair(Eigen::VectorXd(n.mean()), Eigen::VectorXd(n.var()));
  };
  auto [actor_mean, actor_var] = norm_sums(out.actor_normalizer());
  auto [critic_mean, critic_var] = norm_sums(out.critic_normalizer());
  double actor_count = out.actor_normalizer().count(), critic_count = out.critic_normalizer().count();
  std::int64_t steps = out.adam().steps();
  for (size_t i = 1; i < paths.size(); ++i) {
    const auto owner = load_agent(paths[i]);
    const auto& a = static_cast<const AgentImpl&>(*owner);
    check_same(out, paths[0], a, paths[i]);
    theta += a.theta().cast<double>();
    m += a.adam().m().cast<double>();
    v += a.adam().v().cast<double>();
    actor_mean += a.actor_normalizer().mean();
    actor_var += a.actor_normalizer().var();
    critic_mean += a.critic_normalizer().mean();
    critic_var += a.critic_normalizer().var();
    actor_count += a.actor_normalizer().count();
    critic_count += a.critic_normalizer().count();
    steps = std::max(steps, a.adam().steps());
  }
  out.theta() = (theta / k).cast<float>();
  out.adam().m() = (m / k).cast<float>();
  out.adam().v() = (v / k).cast<float>();
  out.adam().set_steps(steps);
  // a ρ₁ pair's rows keep mean 0 and equal variances in every file, hence in the average
  out.actor_normalizer().set_state(actor_count / k, actor_mean / k, actor_var / k);
  out.critic_normalizer().set_state(critic_count / k, critic_mean / k, critic_var / k);
  return first_owner;
}

}  // namespace gear::policies
