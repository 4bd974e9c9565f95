// gear bench nn: single-thread throughput of a variant's actor and critic at one batch
// size — inference forward, and training (forward + backward + Adam step) — per network
// and for the whole agent through the Agent interface. Last line: JSON.
#include <Eigen/Core>
#include <chrono>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "harness/observation.h"
#include "physics/rng.h"
#include "policies/adam.h"
#include "policies/agent.h"
#include "policies/variants.h"

namespace gear::cli {
namespace {

namespace obs = harness::obs;
using Clock = std::chrono::steady_clock;

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// calls per wall-clock second and per second of this thread's CPU time (they differ when
// the machine is oversubscribed; on an idle machine they agree)
struct Rate {
  double wall = 0;
  double cpu = 0;
};

// runs f repeatedly for at least `seconds` of CPU time (and at least 3 times)
template <class F>
Rate rate(double seconds, F&& f) {
  f();  // warm-up: sizes caches
  int n = 0;
  const auto t0 = Clock::now();
  const double c0 = thread_cpu_seconds();
  double dc = 0;
  do {
    f();
    ++n;
    dc = thread_cpu_seconds() - c0;
  } while (dc < seconds || n < 3);
  const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
  return {n / dt, n / dc};
}

struct Options {
  std::string variant = "mlp-multihead-film";
  int batch = 4096;
  int hidden = 128;
  int layers = 2;
  int film_hidden = 64;
  double seconds = 1.0;
  std::uint64_t seed = 1;
};

nlohmann::json bench_network(const policies::Network<float>& net, int B, double seconds,
                             Rng& rng) {
  Eigen::VectorXf theta(net.param_count());
  net.init(theta.data(), rng);
  Eigen::MatrixXf x(net.in_dim(), B);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.normal());
  Eigen::VectorXi task(B);
  for (int j = 0; j < B; ++j) task(j) = j % harness::kTaskCount;
  Eigen::MatrixXf y(net.out_dim(), B), dy = Eigen::MatrixXf::Constant(net.out_dim(), B, 1e-3f);
  Eigen::VectorXf grad(theta.size());
  policies::Adam adam(static_cast<int>(theta.size()));
  auto cache = net.make_cache();
  const Rate fwd = rate(seconds, [&] { net.forward(theta.data(), x, task, *cache, y); });
  const Rate train = rate(seconds, [&] {
    grad.setZero();
    net.forward(theta.data(), x, task, *cache, y);
    net.backward(theta.data(), dy, *cache, grad.data(), nullptr);
    policies::clip_grad_norm(grad, 1.0);
    adam.step(theta, grad, 1e-4);
  });
  return {{"params", net.param_count()},
          {"forward_samples_per_s", fwd.wall * B},
          {"train_samples_per_s", train.wall * B},
          {"forward_samples_per_cpu_s", fwd.cpu * B},
          {"train_samples_per_cpu_s", train.cpu * B}};
}

void run(const Options& o) {
  if (o.batch < 1) throw std::invalid_argument("bench nn: --batch must be ≥ 1, got " + std::to_string(o.batch));
  Eigen::setNbThreads(1);
  policies::AgentConfig cfg;
  cfg.hidden = o.hidden;
  cfg.layers = o.layers;
  cfg.film_hidden = o.film_hidden;
  const auto& spec = policies::variant_spec(o.variant);
  Rng rng(o.seed);
  const auto nets = policies::build_networks<float>(spec, cfg);
  const auto actor = bench_network(*nets.actor, o.batch, o.seconds, rng);
  const auto critic = bench_network(*nets.critic, o.batch, o.seconds, rng);

  // the whole agent through its interface (what the PPO trainer calls)
  auto agent = policies::make_agent(o.variant, cfg, o.seed);
  const int B = o.batch;
  Eigen::MatrixXf ao(obs::kActorDim, B), co(obs::kCriticDim, B);
  for (Eigen::Index i = 0; i < co.size(); ++i) co.data()[i] = static_cast<float>(rng.normal());
  Eigen::VectorXi task(B);
  for (int j = 0; j < B; ++j) {
    task(j) = j % harness::kTaskCount;
    for (int k = 0; k < harness::kTaskCount; ++k) co(obs::kCmd + k, j) = k == task(j) ? 1.f : 0.f;
  }
  ao = co.topRows(obs::kActorDim);
  agent->update_normalizer(ao, co);
  auto ws = agent->make_workspace();
  Eigen::MatrixXf mean(obs::kActionDim, B), dmean = Eigen::MatrixXf::Constant(obs::kActionDim, B, 1e-3f);
  Eigen::VectorXf value(B), dvalue = Eigen::VectorXf::Constant(B, 1e-3f),
      dlogstd = Eigen::VectorXf::Zero(obs::kActionDim);
  std::vector<policies::Agent::Workspace*> wss{ws.get()};
  const Rate agent_fwd = rate(o.seconds, [&] {
    agent->act_mean(ao, mean);
    agent->value(co, task, value);
  });
  const Rate agent_train = rate(o.seconds, [&] {
    agent->zero_grad(*ws);
    agent->forward_train(*ws, ao, co, task, mean, value);
    agent->backward_train(*ws, dmean, dvalue, dlogstd);
    agent->apply_gradients(wss, 1e-4, 1.0);
  });

  const nlohmann::json out = {
      {"bench", "nn"},
      {"variant", o.variant},
      {"batch", B},
      {"threads", 1},
      {"config", {{"hidden", o.hidden}, {"layers", o.layers}, {"film_hidden", o.film_hidden}}},
      {"actor", actor},
      {"critic", critic},
      {"agent",
       {{"forward_samples_per_s", agent_fwd.wall * B},
        {"train_samples_per_s", agent_train.wall * B},
        {"forward_samples_per_cpu_s", agent_fwd.cpu * B},
        {"train_samples_per_cpu_s", agent_train.cpu * B}}},
      {"git_rev", git_rev()},
  };
  const auto line = [](const char* what, const nlohmann::json& j) {
    std::cout << "  " << what << ": forward " << j["forward_samples_per_s"].get<double>()
              << " samples/s (" << j["forward_samples_per_cpu_s"].get<double>()
              << " per CPU s), train " << j["train_samples_per_s"].get<double>() << " samples/s ("
              << j["train_samples_per_cpu_s"].get<double>() << " per CPU s)\n";
  };
  std::cout << "variant " << o.variant << ", batch " << B << ", one thread\n";
  line("actor ", out["actor"]);
  line("critic", out["critic"]);
  line("agent ", out["agent"]);
  std::cout << out.dump() << std::endl;
}

}  // namespace

void add_bench_nn(CLI::App& bench) {
  auto opts = std::make_shared<Options>();
  auto* cmd = bench.add_subcommand("nn", "network throughput, one thread (forward; forward + backward + Adam)");
  cmd->add_option("--variant", opts->variant, "variant name (gear variants)")->capture_default_str();
  // the limits of a saved agent (policies/agent.h) and a batch that fits in memory
  cmd->add_option("--batch", opts->batch, "columns per call")->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--hidden", opts->hidden, "hidden width")->check(CLI::Range(1, policies::kMaxAgentWidth));
  cmd->add_option("--layers", opts->layers, "hidden layers")->check(CLI::Range(1, policies::kMaxAgentLayers));
  cmd->add_option("--film-hidden", opts->film_hidden, "FiLM generator width")
      ->check(CLI::Range(1, policies::kMaxAgentWidth));
  cmd->add_option("--seconds", opts->seconds, "minimum CPU time per measurement (s)")->check(CLI::Range(0.001, 3600.0));
  cmd->add_option("--seed", opts->seed, "parameter and input seed, in [0, 9.2e18]")->check(CLI::Range(0.0, 9.2e18));
  cmd->callback([opts] { run(*opts); });
}

}  // namespace gear::cli
