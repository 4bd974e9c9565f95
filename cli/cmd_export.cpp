// gear export: a trained actor for deployment (docs/deploying.md) — a dependency-free C99
// header plus the .c that compiles it (--format c), or an ONNX model (--format onnx).
// Everything is checked and generated in memory first; the files are then written under
// temporary names and renamed, so a failure leaves --out as it was.
// gear bench export: compiles the exported header with the system C compiler and measures
// single-thread actions per second (JSON on the last line).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cli/commands.h"
#include "cli/text_file.h"
#include "deploy/c_export.h"
#include "deploy/graph_simplify.h"
#include "deploy/onnx_export.h"
#include "harness/sha256.h"
#include "physics/quad_params.h"
#include "policies/agent.h"

namespace gear::cli {
namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string policy, format = "c", out, airframe = "gear_fpv";
};

struct Exported {
  std::vector<std::pair<std::string, std::string>> files;  // name, content
  deploy::CFootprint footprint;
  long long weights = 0;  // floats in the graph
};

Exported build_export(const ExportArgs& a) {
  if (a.format != "c" && a.format != "onnx")
    throw std::runtime_error("--format " + a.format + ": unknown format (expected c or onnx)");
  if (!fs::is_regular_file(a.policy))
    throw std::runtime_error("--policy " + a.policy + ": no such policy file");
  std::unique_ptr<policies::Agent> agent;
  try {
    agent = policies::load_agent(a.policy);
  } catch (const std::exception& e) {
    throw std::runtime_error("--policy " + a.policy + ": cannot load agent: " + e.what());
  }
  physics::QuadParams params;
  try {
    params = physics::preset(a.airframe);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("--airframe: ") + e.what());
  }
  deploy::ExportMeta meta;
  meta.variant = agent->variant();
  meta.policy_file = a.policy;
  meta.policy_sha256 = harness::sha256_file(a.policy);
  meta.git_revision = git_rev();
  meta.airframe = a.airframe;
  meta.f_max_total_n = params.f_max_total_n();
  meta.omega_max_rad_s = params.control.omega_cmd_max_rad_s;
  // the traced actor, rewritten exactly (deploy/graph_simplify.h): what both formats write
  const policies::Graph g = deploy::simplify(agent->actor_graph());
  Exported e;
  e.weights = g.weight_count();
  try {
    if (a.format == "c") {
      e.files.emplace_back("gear_policy.h", deploy::c_header(g, meta, &e.footprint));
      e.files.emplace_back("gear_policy.c", deploy::c_source("gear_policy.h"));
    } else {
      e.files.emplace_back("gear_policy.onnx", deploy::onnx_model(g, meta));
    }
  } catch (const std::invalid_argument& err) {
    throw std::runtime_error("--policy " + a.policy + ": " + err.what());
  }
  return e;
}

void write_export(const ExportArgs& a, const Exported& e) {
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) throw std::runtime_error("--out " + a.out + ": cannot create the directory (" + ec.message() + ")");
  std::vector<std::pair<fs::path, fs::path>> moves;
  try {
    for (const auto& [name, text] : e.files) {
      const fs::path final_path = fs::path(a.out) / name;
      const fs::path tmp = fs::path(a.out) / ("." + name + ".tmp");
      moves.emplace_back(tmp, final_path);
      write_text(tmp, text);
    }
  } catch (...) {
    for (const auto& m : moves) fs::remove(m.first, ec);  // a full disk leaves no half file behind
    throw;
  }
  for (const auto& [tmp, final_path] : moves) fs::rename(tmp, final_path);
}

void run_export(const ExportArgs& a) {
  if (a.out.empty()) throw std::runtime_error("--out: give a directory");
  if (fs::exists(a.out) && !fs::is_directory(a.out))
    throw std::runtime_error("--out " + a.out + ": is a file, expected a directory");
  const Exported e = build_export(a);
  write_export(a, e);
  for (const auto& f : e.files) std::cout << (fs::path(a.out) / f.first).string() << "\n";
  std::cout << "weights: " << e.weights << " floats (" << e.weights * 4 << " bytes as float32)";
  if (a.format == "c")
    std::cout << "; header constant data " << e.footprint.weight_bytes << " bytes, stack "
              << e.footprint.work_floats * 4 << " bytes per call";
  std::cout << "\n";
}

// the C benchmark: calls in sequence, each observation holding the previous action (as in
// flight), so no call can be hoisted or overlapped with the next
const char* kBenchMain = R"(#define _POSIX_C_SOURCE 199309L /* clock_gettime under -std=c99 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "gear_policy.h"
static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
int main(int argc, char **argv) {
  const double seconds = argc > 1 ? atof(argv[1]) : 2.0;
  float obs[GEAR_POLICY_OBS_DIM] = {0}, act[GEAR_POLICY_ACTION_DIM] = {0}, sum = 0.0f;
  long calls = 0, batch = 1000, i;
  double t0, t;
  obs[9] = obs[13] = obs[17] = 1.0f;
  obs[22] = 1.0f;
  t0 = now();
  do {
    for (i = 0; i < batch; ++i) {
      obs[0] = 0.001f * (float)(i % 100);
      obs[18] = act[0] > 1.0f ? 1.0f : (act[0] < -1.0f ? -1.0f : act[0]);
      gear_policy_mean(obs, act);
      sum += act[0];
    }
    calls += batch;
    t = now() - t0;
  } while (t < seconds);
  printf("%ld %.6f %g\n", calls, t, (double)sum);
  return 0;
}
)";

// words of a command-line option, split at blanks (no quoting: a flag with a blank in it
// is not supported)
std::vector<std::string> split_blanks(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// runs argv[0] (looked up in PATH) with stdout and stderr into file; its exit status, or
// -1 when it could not be started or ended by a signal
int run_to_file(const std::vector<std::string>& argv, const std::string& file) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (err != 0) {
    std::ofstream(file) << argv[0] << ": " << std::strerror(err) << "\n";
    return -1;
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct BenchArgs {
  std::string policy, cc = "cc", flags = "-std=c99 -O3 -march=native";
  double seconds = 5.0;
  int repeats = 5;
};

void run_bench_export(const BenchArgs& b) {
  if (!(b.seconds > 0 && b.seconds <= 600)) throw std::runtime_error("--seconds: give (0, 600]");
  if (b.repeats < 1 || b.repeats > 100) throw std::runtime_error("--repeats: give 1 to 100");
  ExportArgs a;
  a.policy = b.policy;
  const Exported e = build_export(a);
  char tmpl[] = "/tmp/gear-bench-export-XXXXXX";
  if (!mkdtemp(tmpl)) throw std::runtime_error("cannot create a temporary directory");
  const fs::path dir = tmpl;
  for (const auto& [name, text] : e.files) write_text(dir / name, text);
  write_text(dir / "bench.c", kBenchMain);
  const std::string exe = (dir / "bench").string();
  // the compiler runs without a shell (--cc and --cflags are split at blanks, nothing in
  // them is interpreted); its own messages go to a file and into the one error line
  std::vector<std::string> argv = split_blanks(b.cc);
  if (argv.empty()) throw std::runtime_error("--cc: empty");
  for (const std::string& f : split_blanks(b.flags)) argv.push_back(f);
  for (const char* f : {"-Wall", "-Wextra", "-Werror", "-o"}) argv.emplace_back(f);
  argv.push_back(exe);
  argv.push_back((dir / "bench.c").string());
  argv.push_back((dir / "gear_policy.c").string());
  argv.emplace_back("-lm");
  std::string compile;
  for (const std::string& x : argv) compile += (compile.empty() ? "" : " ") + x;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string log = (dir / "cc.log").string();
  if (run_to_file(argv, log) != 0) {
    std::string first;
    {
      std::ifstream in(log);
      std::getline(in, first);
    }
    fs::remove_all(dir);
    throw std::runtime_error("compiling the exported header failed: " + compile +
                             (first.empty() ? std::string() : " (" + first + ")"));
  }
  const double compile_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // the machine's other load shows as noise of ±30 % between runs of one binary: the best
  // of --repeats runs is the kernel's speed, the median what a busy machine gives
  const std::string run = exe + " " + std::to_string(b.seconds / b.repeats);
  std::vector<double> rates;
  long calls = 0;
  for (int r = 0; r < b.repeats; ++r) {
    FILE* p = popen(run.c_str(), "r");
    long n = 0;
    double secs = 0, sum = 0;
    const int got = p ? std::fscanf(p, "%ld %lf %lf", &n, &secs, &sum) : 0;
    const int rc = p ? pclose(p) : -1;
    if (got != 3 || rc != 0 || secs <= 0) {
      fs::remove_all(dir);
      throw std::runtime_error("the benchmark program failed");
    }
    calls += n;
    rates.push_back(static_cast<double>(n) / secs);
  }
  fs::remove_all(dir);
  std::sort(rates.begin(), rates.end());
  const double best = rates.back(), median = rates[rates.size() / 2];
  nlohmann::json j{{"bench", "export"},
                   {"policy", b.policy},
                   {"variant", policies::load_agent(b.policy)->variant()},
                   {"compiler", b.cc + " " + b.flags},
                   {"compile_s", compile_s},
                   {"threads", 1},
                   {"calls", calls},
                   {"repeats", b.repeats},
                   {"actions_per_s", best},
                   {"actions_per_s_median", median},
                   {"weights_floats", e.weights},
                   {"header_const_bytes", e.footprint.weight_bytes},
                   {"stack_bytes", e.footprint.work_floats * 4},
                   {"fits_256KiB_flash", e.footprint.weight_bytes <= 256 * 1024}};
  std::cout << "exported " << j["variant"].get<std::string>() << ": "
            << static_cast<long long>(best) << " actions/s (best of " << b.repeats << "; median "
            << static_cast<long long>(median) << "), "
            << e.footprint.weight_bytes << " bytes of constants\n"
            << j.dump() << "\n";
}

}  // namespace

void add_export(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export", "write a trained actor as a C99 header or as ONNX");
  cmd->add_option("--policy", args->policy, "agent file written by gear train")->required();
  cmd->add_option("--format", args->format, "c (gear_policy.h + gear_policy.c) or onnx")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "directory to write into (created if missing)")->required()->check(kNonEmpty);
  cmd->add_option("--airframe", args->airframe, "preset whose thrust and rate limits scale the action")
      ->capture_default_str();
  cmd->callback([args] { run_export(*args); });
}

void add_bench_export(CLI::App& bench) {
  auto args = std::make_shared<BenchArgs>();
  auto* cmd = bench.add_subcommand("export", "actions/s of the exported C actor, one thread");
  cmd->add_option("--policy", args->policy, "agent file")->required();
  cmd->add_option("--cc", args->cc, "C compiler")->capture_default_str();
  cmd->add_option("--cflags", args->flags, "compiler flags")->capture_default_str();
  cmd->add_option("--seconds", args->seconds, "measuring time, all repeats together")
      ->capture_default_str();
  cmd->add_option("--repeats", args->repeats, "runs of the program; the best and the median are printed")
      ->capture_default_str();
  cmd->callback([args] { run_bench_export(*args); });
}

}  // namespace gear::cli
