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

  GearRun gear(const std::string& args) {
    const std::string o = (tmp / "stdout.txt").string(), e = (tmp / "stderr.txt").string();
    const std::string cmd = "cd '" + kSrc + "' && '" + kGear + "' " + args + " >'" + o +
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
