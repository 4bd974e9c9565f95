// Tests of deploy/c_export.cpp: the header compiles as strict C99 with warnings as errors,
// and a C program fed 10,000 recorded observations of every task reproduces the agent's
// own act_mean (≤ 1e-5 in normalised action units) and the physical CTBR scaling, for
// GEAR, the MLP and one agent of each remaining architecture family.
#include "deploy/c_export.h"

#include <gtest/gtest.h>

#include <iostream>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "deploy/graph_simplify.h"
#include "harness/observation.h"
#include "tests/deploy/export_test_util.h"

namespace gear::deploy {
namespace {

namespace obs = harness::obs;
using policies::GraphOp;

// reads N observations from argv[1], writes the means to argv[2] and the CTBR to argv[3]
const char* kDriver = R"(#include <stdio.h>
#include <stdlib.h>
#include "gear_policy.h"
int main(int argc, char **argv) {
  float o[GEAR_POLICY_OBS_DIM], m[GEAR_POLICY_ACTION_DIM], c[GEAR_POLICY_ACTION_DIM];
  float a[GEAR_POLICY_ACTION_DIM];
  FILE *in, *mean, *ctbr;
  if (argc != 4) return 2;
  in = fopen(argv[1], "rb");
  mean = fopen(argv[2], "wb");
  ctbr = fopen(argv[3], "wb");
  if (!in || !mean || !ctbr) return 3;
  while (fread(o, sizeof o, 1, in) == 1) {
    gear_policy_mean(o, m);
    gear_policy_act(o, c, a);
    fwrite(m, sizeof m, 1, mean);
    fwrite(c, sizeof c, 1, ctbr);
  }
  fclose(in);
  fclose(mean);
  fclose(ctbr);
  return 0;
}
)";

// compiles dir/gear_policy.h with the driver at the given flags and returns the means for o
// (the CTBR are left in dir/ctbr.bin)
Eigen::MatrixXf run_header(const fs::path& dir, const Eigen::MatrixXf& o, const std::string& flags) {
  const std::string d = dir.string();
  std::ofstream(dir / "gear_policy.c") << c_source("gear_policy.h");
  std::ofstream(dir / "driver.c") << kDriver;
  write_floats(dir / "obs.bin", o);
  std::string log;
  EXPECT_EQ(shell("cc " + flags + " -o " + d + "/driver " + d + "/driver.c " + d + "/gear_policy.c -lm", &log), 0)
      << log;
  EXPECT_EQ(shell(d + "/driver " + d + "/obs.bin " + d + "/mean.bin " + d + "/ctbr.bin", &log), 0) << log;
  return read_floats(dir / "mean.bin", obs::kActionDim, static_cast<int>(o.cols()));
}

TEST(CExport, HeaderCompilesAsC99AndReproducesTheAgent) {
  const Eigen::MatrixXf& o = recorded_observations();
  // every task is in the recording
  for (int k = 0; k < 4; ++k) EXPECT_GT(o.row(obs::kCmd + k).sum(), 500.0f) << k;
  for (auto& c : export_cases()) {
    SCOPED_TRACE(c.name);
    const fs::path dir = scratch_dir("c_" + c.name);
    const ExportMeta meta = test_meta(*c.agent);
    CFootprint fp;
    // what gear export writes: the simplified graph
    std::ofstream(dir / "gear_policy.h") << c_header(simplify(c.agent->actor_graph()), meta, &fp);
    Eigen::MatrixXf want(obs::kActionDim, o.cols());
    c.agent->act_mean(o, want);
    EXPECT_GT(want.cwiseAbs().maxCoeff(), 1e-2f);
    // the portable build (multiply and add) and the benchmark's (fmaf where FP_FAST_FMAF,
    // vectorised); the CTBR checks below read the last one
    Eigen::MatrixXf ctbr;
    static const char* const kFlags[] = {"-std=c99 -pedantic -Wall -Wextra -Werror -O2",
                                         "-std=c99 -pedantic -Wall -Wextra -Werror -O3 -march=native"};
    for (const char* flags : kFlags) {
      SCOPED_TRACE(flags);
      const Eigen::MatrixXf got = run_header(dir, o, flags);
      ASSERT_FALSE(::testing::Test::HasFailure());
      ctbr = read_floats(dir / "ctbr.bin", obs::kActionDim, static_cast<int>(o.cols()));
      EXPECT_LE((got - want).cwiseAbs().maxCoeff(), 1e-5f);
      std::cout << c.name << " (" << flags << "): max |C - gear| = "
                << (got - want).cwiseAbs().maxCoeff() << "\n";
    }
    // CTBR: clip, then thrust (a0 + 1)/2 · f_max and rates a · ω_max
    const Eigen::MatrixXf a = want.cwiseMax(-1.0f).cwiseMin(1.0f);
    for (Eigen::Index j = 0; j < o.cols(); ++j) {
      EXPECT_NEAR(ctbr(0, j), 0.5f * (a(0, j) + 1) * meta.f_max_total_n, 1e-4);
      for (int i = 1; i < 4; ++i) EXPECT_NEAR(ctbr(i, j), a(i, j) * meta.omega_max_rad_s, 1e-3);
      if (::testing::Test::HasFailure()) break;
    }
    // the arena holds what is live, less than one slot per node
    long long all = 0;
    const policies::Graph traced = c.agent->actor_graph();
    for (const auto& n : traced.nodes()) all += n.size;
    EXPECT_LT(fp.work_floats, all);
    EXPECT_GT(fp.weight_bytes, 4 * traced.weight_count() / 2);
    fs::remove_all(dir);
  }
}

// the simplified graph's header computes the traced graph's numbers, bit for bit (the sign
// of a zero aside: an identity affine turns -0 into +0), with either build
TEST(CExport, SimplifiedHeaderGivesTheTracedHeadersNumbers) {
  const Eigen::MatrixXf& o = recorded_observations();
  for (auto& c : export_cases()) {
    SCOPED_TRACE(c.name);
    const ExportMeta meta = test_meta(*c.agent);
    const policies::Graph g = c.agent->actor_graph();
    for (const std::string flags : {"-std=c99 -O2", "-std=c99 -O3 -march=native"}) {
      SCOPED_TRACE(flags);
      const fs::path a = scratch_dir("exact_a_" + c.name), b = scratch_dir("exact_b_" + c.name);
      std::ofstream(a / "gear_policy.h") << c_header(simplify(g), meta, nullptr);
      std::ofstream(b / "gear_policy.h") << c_header(g, meta, nullptr);
      const Eigen::MatrixXf x = run_header(a, o, flags), y = run_header(b, o, flags);
      ASSERT_EQ(x.size(), y.size());
      long long differ = 0;
      for (Eigen::Index i = 0; i < x.size(); ++i) differ += !(x.data()[i] == y.data()[i]);
      EXPECT_EQ(differ, 0);
      fs::remove_all(a);
      fs::remove_all(b);
    }
  }
}

// the libm-free exponential behind elu, tanh and sigmoid, at the edges of its range: NaN
// passes through, ±inf and huge arguments saturate, tiny ones keep their precision
TEST(CExport, ActivationsAtTheEdgesMatchTheInterpreter) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> values = {nan, inf, -inf, 1e30f, -1e30f, 200.0f, -200.0f, 88.5f, -87.5f,
                                     30.0f, -30.0f, 1.0f, -1.0f, 1e-3f, -1e-3f, 1e-30f, 0.0f};
  policies::Graph g(obs::kActorDim);
  const int x = g.rows(0, 0, 4);
  g.set_output(g.add(g.add(g.unary(GraphOp::elu, x), g.unary(GraphOp::tanh, x)),
                     g.affine(g.unary(GraphOp::sigmoid, x), 0.0f, 1000.0f)));
  Eigen::MatrixXf o = Eigen::MatrixXf::Zero(obs::kActorDim, static_cast<Eigen::Index>(values.size()));
  for (size_t j = 0; j < values.size(); ++j)
    for (int i = 0; i < 4; ++i) o(i, static_cast<Eigen::Index>(j)) = values[(j + static_cast<size_t>(i)) % values.size()];
  const fs::path dir = scratch_dir("edges");
  std::ofstream(dir / "gear_policy.h") << c_header(g, ExportMeta{}, nullptr);
  for (const std::string flags : {"-std=c99 -O2", "-std=c99 -O3 -march=native"}) {
    SCOPED_TRACE(flags);
    const Eigen::MatrixXf got = run_header(dir, o, flags);
    for (Eigen::Index j = 0; j < o.cols(); ++j) {
      const Eigen::VectorXf want = g.run(o.col(j));
      for (int i = 0; i < 4; ++i) {
        SCOPED_TRACE("input " + std::to_string(o(i, j)));
        if (std::isnan(want(i))) {
          EXPECT_TRUE(std::isnan(got(i, j)));
        } else if (std::isinf(want(i))) {
          EXPECT_EQ(got(i, j), want(i));
        } else {
          EXPECT_NEAR(got(i, j), want(i), 1e-6f * (1.0f + std::abs(want(i))));
        }
      }
    }
  }
  fs::remove_all(dir);
}

TEST(CExport, HeaderCarriesProvenanceAndLayout) {
  auto cases = export_cases();
  ExportMeta meta = test_meta(*cases[0].agent);
  meta.policy_sha256 = std::string(64, 'a');
  meta.git_revision = "abc123";
  const std::string h = c_header(cases[0].agent->actor_graph(), meta, nullptr);
  EXPECT_NE(h.find("emlp-multihead-film"), std::string::npos);
  EXPECT_NE(h.find(std::string(64, 'a')), std::string::npos);
  EXPECT_NE(h.find("gear revision  abc123"), std::string::npos);
  EXPECT_NE(h.find("obs[22..25] task one-hot"), std::string::npos);
  EXPECT_EQ(h.find("malloc"), std::string::npos);
}

TEST(CExport, RefusesANonFiniteWeightOrAWrongShape) {
  policies::Graph g(obs::kActorDim);
  Eigen::MatrixXf w = Eigen::MatrixXf::Zero(4, obs::kActorDim);
  w(1, 2) = std::numeric_limits<float>::quiet_NaN();
  g.dense(0, w, Eigen::VectorXf::Zero(4));
  ExportMeta meta;
  EXPECT_THROW(c_header(g, meta, nullptr), std::invalid_argument);
  policies::Graph three(obs::kActorDim);
  three.rows(0, 0, 3);
  EXPECT_THROW(c_header(three, meta, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace gear::deploy
