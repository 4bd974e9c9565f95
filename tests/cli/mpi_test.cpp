// End-to-end tests of the MPI ranks (comm/, docs/scaling.md) through mpirun -np 2: an
// evaluation split over two ranks gives results.json "results" identical to one process
// (any --threads); data-parallel training on two ranks of one thread gives the policy and
// log of one process of two threads, also across a resume; ablate train spreads a
// campaign's runs over the ranks; a job the ranks cannot split (more ranks than episodes,
// a one-process subcommand) fails from rank 0 with a non-zero exit and nothing written.
// Skipped when gear was built without MPI.
#include <nlohmann/json.hpp>

#include "gear_cli.h"

namespace {

using namespace gear_cli_test;
using nlohmann::json;

class Mpi : public GearCli {
 protected:
  void SetUp() override {
#ifndef GEAR_TEST_MPI
    GTEST_SKIP() << "gear built without MPI (GEAR_MPI=OFF)";
#endif
    GearCli::SetUp();
  }
  // the ranks' temporary files go to tmp/scratch, which the tests can inspect
  GearRun mpi(int k, const std::string& args) {
    fs::create_directories(tmp / "scratch");
    return gear_with("TMPDIR='" + (tmp / "scratch").string() + "' mpirun --allow-run-as-root --oversubscribe -np " +
                         std::to_string(k) + " '" + kGear + "'",
                     args);
  }
};

const std::string kScenarios =
    " --scenario scenarios/smoke/hover.json --scenario scenarios/smoke/flip.json --episodes 40 --no-plots";

TEST_F(Mpi, EvalOnTwoRanksEqualsOneProcess) {
  const std::string pol = " --policy geometric --policy policies/emlp-multihead-film/policy";
  const GearRun two = mpi(2, "eval" + pol + kScenarios + " --threads 1 --out " + (tmp / "two").string());
  ASSERT_EQ(two.rc, 0) << two.err;
  EXPECT_NE(two.out.find("on each of 2 MPI ranks"), std::string::npos) << two.out;
  for (const char* threads : {"1", "2"}) {
    const fs::path one = tmp / (std::string("one") + threads);
    const GearRun r = gear("eval" + pol + kScenarios + " --threads " + threads + " --out " + one.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    const json a = json::parse(slurp(one / "results.json")), b = json::parse(slurp(tmp / "two" / "results.json"));
    EXPECT_EQ(a.at("results"), b.at("results")) << threads;
    EXPECT_EQ(a.at("ranks"), 1);
    EXPECT_EQ(b.at("ranks"), 2);
  }
}

// the deterministic columns of a train_log.csv (all but the timing ones)
std::string log_without_timing(const fs::path& csv) {
  std::istringstream in(slurp(csv));
  std::string line, out;
  std::vector<bool> keep;
  for (bool head = true; std::getline(in, line); head = false) {
    std::istringstream cells(line);
    std::string cell;
    for (size_t i = 0; std::getline(cells, cell, ','); ++i) {
      if (head) keep.push_back(cell.find("_s") == std::string::npos && cell != "sps");
      if (i < keep.size() && keep[i]) out += cell + ",";
    }
    out += "\n";
  }
  return out;
}

TEST_F(Mpi, TrainOnTwoRanksEqualsOneProcessAndResumes) {
  // one process of two threads vs two ranks of one thread: the same env blocks, the same
  // minibatch parts, gradients summed exactly (docs/scaling.md)
  json cfg = json::parse(slurp(kSrc + "/policies/configs/hover_smoke.json"));
  cfg["checkpoint_every"] = 3;
  std::ofstream(tmp / "cfg.json") << cfg.dump(2);
  const std::string base = "train --variant emlp-multihead-film --config " + (tmp / "cfg.json").string();
  const GearRun one = gear(base + " --threads 2 --steps 40000 --out " + (tmp / "one").string());
  ASSERT_EQ(one.rc, 0) << one.err;
  // two ranks, interrupted after 20k steps and resumed to 40k
  const GearRun half = mpi(2, base + " --threads 1 --steps 20000 --out " + (tmp / "two").string());
  ASSERT_EQ(half.rc, 0) << half.err;
  const GearRun rest = mpi(2, "train --resume --steps 40000 --out " + (tmp / "two").string());
  ASSERT_EQ(rest.rc, 0) << rest.err;
  EXPECT_EQ(slurp(tmp / "one" / "policy"), slurp(tmp / "two" / "policy"));
  EXPECT_EQ(log_without_timing(tmp / "one" / "train_log.csv"), log_without_timing(tmp / "two" / "train_log.csv"));
  // rank 0 alone reports and writes: no second progress stream, no scratch copy left
  EXPECT_EQ(rest.err.find("rank 1"), std::string::npos) << rest.err;
  for (const auto& e : fs::directory_iterator(tmp / "scratch"))
    EXPECT_EQ(e.path().filename().string().rfind("gear-train-rank", 0), std::string::npos) << e.path();
}

TEST_F(Mpi, AblateTrainSpreadsRunsOverRanks) {
  const fs::path c = tiny_campaign(tmp);
  const GearRun r = mpi(2, "ablate train --campaign '" + c.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("[rank 0] ablate: run 1/4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[rank 1] ablate: run 2/4"), std::string::npos) << r.out;
  for (const char* v : {"mlp-multihead-film", "emlp-multihead-film"})
    for (const char* s : {"seed1", "seed2"}) EXPECT_TRUE(fs::exists(tmp / "policies" / v / s / "policy")) << v << s;
}

// with a recipe that selects its policy, every rank selects for its own run alone: the
// selection of a run trained on a rank equals that of the same run trained in one process
TEST_F(Mpi, AblateTrainRanksSelectTheirOwnRuns) {
  const fs::path c = tiny_campaign(tmp);
  json r = json::parse(slurp(tmp / "recipe.json"));
  r["select"] = {{"scenarios", {"scenarios/smoke/hover.json"}}, {"episodes", 8}, {"snapshots", 2}, {"stage", "tune"}};
  std::ofstream(tmp / "recipe.json") << r.dump(2);
  const GearRun m = mpi(2, "ablate train --campaign '" + c.string() + "' --max-runs 3");
  ASSERT_EQ(m.rc, 0) << m.err;
  const GearRun one = gear("train --variant mlp-multihead-film --config '" + (tmp / "recipe.json").string() +
                           "' --seed 1 --threads 1 --out '" + (tmp / "direct").string() + "'");
  ASSERT_EQ(one.rc, 0) << one.err;
  const auto candidates = [](const fs::path& f) {
    json c = json::parse(slurp(f)).at("candidates");
    for (auto& x : c) x.erase("policy"), x.erase("wall_s");
    return c;
  };
  EXPECT_EQ(candidates(tmp / "policies/mlp-multihead-film/seed1/selection.json"),
            candidates(tmp / "direct/selection.json"));
  EXPECT_TRUE(fs::exists(tmp / "policies/emlp-multihead-film/seed1/selection.json"));  // rank 1's run
  EXPECT_TRUE(fs::exists(tmp / "policies/mlp-multihead-film/seed2/selection.json"));   // rank 0's second
}

TEST_F(Mpi, JobsTheRanksCannotSplitFailFromRankZero) {
  const GearRun few = mpi(2, "eval --policy geometric --scenario scenarios/smoke/hover.json --episodes 1 --out " +
                                 (tmp / "out").string());
  EXPECT_NE(few.rc, 0);
  EXPECT_NE(few.err.find("gear: error: mpirun -np 2: more ranks than the 1 episodes"), std::string::npos) << few.err;
  EXPECT_FALSE(fs::exists(tmp / "out"));
  json cfg = json::parse(slurp(kSrc + "/policies/configs/hover_smoke.json"));
  cfg["ppo"]["n_envs"] = 2;
  std::ofstream(tmp / "two_envs.json") << cfg.dump(2);
  const GearRun envs = mpi(3, "train --variant mlp-backbone --config " + (tmp / "two_envs.json").string() +
                                  " --threads 1 --out " + (tmp / "train").string());
  EXPECT_NE(envs.rc, 0);
  EXPECT_NE(envs.err.find("gear: error: mpirun -np 3: more ranks than ppo.n_envs (2)"), std::string::npos) << envs.err;
  EXPECT_FALSE(fs::exists(tmp / "train"));
  const GearRun one = mpi(2, "fly --policy geometric --sequence scenarios/sequences/power_loop.json --out " +
                                 (tmp / "fly").string());
  EXPECT_NE(one.rc, 0);
  EXPECT_NE(one.err.find("gear fly runs in one process"), std::string::npos) << one.err;
  EXPECT_FALSE(fs::exists(tmp / "fly"));
}

}  // namespace
