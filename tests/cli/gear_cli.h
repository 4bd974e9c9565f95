// Shared fixture of the end-to-end CLI tests: a fresh temporary directory per test and
// gear(args), which runs build/gear from the source root as a person would and captures
// its exit status, stdout and stderr.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace gear_cli_test {

namespace fs = std::filesystem;

inline const std::string kGear = std::string(GEAR_BINARY_DIR) + "/gear";
inline const std::string kSrc = GEAR_SOURCE_DIR;

struct GearRun {
  int rc = -1;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// one numeric column of a train_log.csv (or any CSV with a header row)
inline std::vector<double> csv_column(const fs::path& csv, const std::string& name) {
  std::istringstream in(slurp(csv));
  std::string line, cell;
  std::getline(in, line);
  int col = -1, k = 0;
  for (std::istringstream h(line); std::getline(h, cell, ','); ++k)
    if (cell == name) col = k;
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::istringstream r(line);
    for (int i = 0; std::getline(r, cell, ','); ++i)
      if (i == col) v.push_back(std::stod(cell));
  }
  return v;
}

// a tiny campaign in dir: the hover smoke config split into two stages of 8192 steps, two
// variants x two seeds, the smoke hover scenario (16 episodes); patch is merged over it
inline fs::path tiny_campaign(const fs::path& dir, const nlohmann::json& patch = nlohmann::json::object()) {
  nlohmann::json r = nlohmann::json::parse(slurp(kSrc + "/policies/configs/hover_smoke.json"));
  r.erase("total_steps");
  r["threads"] = 1;
  r["checkpoint_every"] = 1;
  r["stages"] = {{{"name", "base"}, {"total_steps", 8192}}, {{"name", "tune"}, {"total_steps", 8192}}};
  std::ofstream(dir / "recipe.json") << r.dump(2);
  nlohmann::json c = {{"name", "tiny"},
                      {"variants", {"mlp-multihead-film", "emlp-multihead-film"}},
                      {"seeds", {1, 2}},
                      {"recipe", (dir / "recipe.json").string()},
                      {"suite", {"scenarios/smoke/hover.json"}},
                      {"episodes", 16},
                      {"threads", 1},
                      {"policies_dir", (dir / "policies").string()},
                      {"work_dir", (dir / "work").string()}};
  c.merge_patch(patch);
  std::ofstream(dir / "campaign.json") << c.dump(2);
  return dir / "campaign.json";
}

class GearCli : public ::testing::Test {
 protected:
  void SetUp() override {
    tmp = fs::temp_directory_path() /
          ("gear_cli_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(tmp);
    fs::create_directories(tmp);
  }
  void TearDown() override { fs::remove_all(tmp); }

  GearRun gear(const std::string& args) { return gear_with("'" + kGear + "'", args); }
  // runs launcher (e.g. "mpirun -np 2 '.../gear'") with args
  GearRun gear_with(const std::string& launcher, const std::string& args) {
    const std::string o = (tmp / "stdout.txt").string(), e = (tmp / "stderr.txt").string();
    const std::string cmd = "cd '" + kSrc + "' && " + launcher + " " + args + " >'" + o +
                            "' 2>'" + e + "'";
    const int status = std::system(cmd.c_str());
    GearRun r;
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(o);
    r.err = slurp(e);
    fs::remove(o);
    fs::remove(e);
    return r;
  }

  fs::path tmp;
};

}  // namespace gear_cli_test
