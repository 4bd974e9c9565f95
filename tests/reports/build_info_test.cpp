// Tests reports/build_info.cpp: the machine a result was made on is recorded (the CPU from
// /proc/cpuinfo, the C library).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "reports/eval_report.h"

namespace gear::reports {
namespace {

// the value of "model name" of the first processor, or "" where /proc/cpuinfo has none
std::string cpuinfo_model_name() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line) && !line.empty();) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto start = line.find_first_not_of(" \t", line.find(':') + 1);
    return start == std::string::npos ? "" : line.substr(start);
  }
  return "";
}

TEST(BuildInfo, RecordsTheCpuAndTheCLibrary) {
  const BuildInfo b = this_build("abc123");
  EXPECT_EQ(b.git_rev, "abc123");
  const std::string name = cpuinfo_model_name();
  if (name.empty()) {
    EXPECT_EQ(b.cpu, "unknown");
  } else {
    EXPECT_EQ(b.cpu.rfind(name + " (family ", 0), 0u) << b.cpu;
    EXPECT_EQ(b.cpu.find(" model ?"), std::string::npos) << b.cpu;
  }
  EXPECT_EQ(b.libc.rfind("glibc 2.", 0), 0u) << b.libc;
}

}  // namespace
}  // namespace gear::reports
