// gear bench physics: throughput of the batched Bullet simulator with a constant hover
// action. Prints progress to stderr and, as its last stdout line, one JSON object.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>

#include "cli/commands.h"
#include "physics/batch_sim.h"
#include "physics/quad_params.h"

namespace gear::cli {

namespace {
// CPU seconds used by this process, all threads (the machine may be shared: wall-clock
// throughput alone would hide how much of the CPU this run actually got)
double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct BenchPhysicsOptions {
  int envs = 2048;
  double seconds = 5.0;
  int threads = 0;  // 0: all hardware threads
  std::string preset = "gear_fpv";
};

void run_bench_physics(const BenchPhysicsOptions& o) {
  if (o.envs < 1) throw std::invalid_argument("--envs = " + std::to_string(o.envs) + " (expected >= 1)");
  if (!(o.seconds > 0.0))
    throw std::invalid_argument("--seconds = " + std::to_string(o.seconds) + " (expected > 0)");
  if (o.threads < 0)
    throw std::invalid_argument("--threads = " + std::to_string(o.threads) + " (expected >= 0)");
  const physics::QuadParams params = physics::preset(o.preset);
  physics::BatchSim sim(o.envs, o.threads, params);

  Eigen::Matrix4Xd actions(4, o.envs);
  actions.setZero();
  actions.row(0).setConstant(params.hover_thrust_n());

  // warm-up (page faults, caches), then timed steps until the budget is spent
  for (int k = 0; k < 10; ++k) sim.step(actions);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const double cpu0 = process_cpu_s();
  long long steps = 0;
  double elapsed = 0.0;
  while (elapsed < o.seconds) {
    sim.step(actions);
    ++steps;
    elapsed = std::chrono::duration<double>(clock::now() - t0).count();
  }
  const double cpu = process_cpu_s() - cpu0;
  int running = 0;
  for (int i = 0; i < o.envs; ++i) running += sim.status(i) == ExitStatus::running;

  const double env_steps = static_cast<double>(steps) * o.envs;
  const double sps = env_steps / elapsed;
  const int substeps = params.control.substeps;
  std::fprintf(stderr, "bench physics: %lld batch steps of %d envs in %.2f s, %d still running\n",
               steps, o.envs, elapsed, running);
  std::printf(
      "{\"bench\": \"physics\", \"preset\": \"%s\", \"envs\": %d, \"threads\": %d, "
      "\"hardware_threads\": %u, \"substeps\": %d, \"seconds\": %.3f, \"batch_steps\": %lld, "
      "\"env_steps_per_s\": %.0f, \"ns_per_env_step\": %.1f, \"ns_per_body_substep\": %.1f, "
      "\"cpu_s\": %.3f, \"cpu_utilisation\": %.2f, \"env_steps_per_cpu_s\": %.0f, "
      "\"envs_running_at_end\": %d, \"git_rev\": \"%s\"}\n",
      o.preset.c_str(), o.envs, sim.threads(), std::thread::hardware_concurrency(), substeps,
      elapsed, steps, sps, 1e9 / sps, 1e9 / sps / substeps, cpu, cpu / elapsed, env_steps / cpu,
      running, git_rev());
}
}  // namespace

void add_bench_physics(CLI::App& bench) {
  auto opts = std::make_shared<BenchPhysicsOptions>();
  auto* cmd = bench.add_subcommand("physics", "batched Bullet quadrotor simulation throughput");
  cmd->add_option("--envs", opts->envs, "number of drones")->capture_default_str()->check(CLI::Range(1, 1000000));
  cmd->add_option("--seconds", opts->seconds, "timed duration (s)")->capture_default_str()->check(CLI::Range(0.001, 3600.0));
  cmd->add_option("--threads", opts->threads, "worker threads (0: all cores)")->capture_default_str()->check(CLI::Range(0, 256));
  cmd->add_option("--preset", opts->preset, "airframe preset (gear_fpv, crazyflie)")
      ->capture_default_str();
  cmd->callback([opts] { run_bench_physics(*opts); });
}

}  // namespace gear::cli
