// Shared by the exporter tests: observations recorded from real rollouts of every task
// (the shipped GEAR policy flying the training distribution), the agents to export (the
// two trained policies and a perturbed fresh agent of each remaining architecture family),
// a scratch directory, and shell commands with their output.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "deploy/export_meta.h"
#include "harness/vec_env.h"
#include "tests/policies/perturbed_agent.h"

namespace gear::deploy {

namespace fs = std::filesystem;

// 100 envs × 100 policy steps = 10,000 actor observations (kActorDim × 10,000)
inline const Eigen::MatrixXf& recorded_observations() {
  static const Eigen::MatrixXf obs = [] {
    auto gear = policies::load_agent(std::string(GEAR_SOURCE_DIR) + "/policies/emlp-multihead-film/policy");
    const auto pilot = gear->as_policy();
    harness::VecEnv env(harness::TrainTasks{}, 100, 2, 3);
    Eigen::MatrixXf out(harness::obs::kActorDim, 100 * 100);
    Eigen::MatrixXf act(harness::obs::kActionDim, 100);
    for (int t = 0; t < 100; ++t) {
      out.middleCols(100 * t, 100) = env.actor_obs();
      pilot->act(env.actor_obs(), act);
      env.step(act);
    }
    return out;
  }();
  return obs;
}

struct Case {
  std::string name;
  std::unique_ptr<policies::Agent> agent;
};

// GEAR and the MLP as trained; one perturbed fresh agent per remaining family: plain MLP,
// Xing et al., EMLP without conditioning, EMLP with IFiLM, EMLP with the vector readout
// (with the reflection canonicalisation on)
inline std::vector<Case> export_cases() {
  std::vector<Case> c;
  const std::string p = std::string(GEAR_SOURCE_DIR) + "/policies/";
  c.push_back({"gear", policies::load_agent(p + "emlp-multihead-film/policy")});
  c.push_back({"mlp", policies::load_agent(p + "mlp-multihead-film/policy")});
  const auto& o = recorded_observations();
  int seed = 20;
  for (const char* v : {"mlp-backbone", "mlp-baseline-xing", "emlp-backbone", "emlp-multihead-ifilm",
                        "emlp-vec-multihead-film"})
    c.push_back({v, policies::perturbed_agent(v, std::string(v) == "emlp-vec-multihead-film", o, ++seed)});
  return c;
}

inline fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("gear_deploy_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// runs a shell command; returns its exit status, and its combined output in *out
inline int shell(const std::string& cmd, std::string* out = nullptr) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::string s;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) s.append(buf, n);
  const int rc = pclose(p);
  if (out) *out = s;
  return rc;
}

inline void write_floats(const fs::path& p, const Eigen::MatrixXf& m) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(m.data()), static_cast<std::streamsize>(m.size() * 4));
}

inline Eigen::MatrixXf read_floats(const fs::path& p, int rows, int cols) {
  Eigen::MatrixXf m(rows, cols);
  std::ifstream f(p, std::ios::binary);
  f.read(reinterpret_cast<char*>(m.data()), static_cast<std::streamsize>(m.size() * 4));
  if (f.gcount() != m.size() * 4) ADD_FAILURE() << p << ": short read";
  return m;
}

inline ExportMeta test_meta(const policies::Agent& a) {
  ExportMeta m;
  m.variant = a.variant();
  m.policy_file = "test";
  m.policy_sha256 = std::string(64, '0');
  m.git_revision = "test";
  m.airframe = "gear_fpv";
  m.f_max_total_n = 18.5;
  m.omega_max_rad_s = 20.0;
  return m;
}

}  // namespace gear::deploy
