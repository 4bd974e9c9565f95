// Build provenance recorded in every result file.
#include <Eigen/Core>
#include <fstream>
#include <map>
#include <string>

#include "reports/eval_report.h"

#ifdef __GLIBC__
#include <gnu/libc-version.h>
#endif

namespace gear::reports {
namespace {

// "model name (family F model M stepping S)" of the first processor in /proc/cpuinfo
std::string cpu_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  std::map<std::string, std::string> field;  // key -> value, of the first processor only
  while (std::getline(in, line) && !line.empty()) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon), value = line.substr(colon + 1);
    key.erase(key.find_last_not_of(" \t") + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    field[key] = value;
  }
  const auto get = [&](const char* key) {
    const auto it = field.find(key);
    return it == field.end() ? std::string("?") : it->second;
  };
  if (!field.count("model name")) return "unknown";
  return get("model name") + " (family " + get("cpu family") + " model " + get("model") + " stepping " +
         get("stepping") + ")";
}

}  // namespace

BuildInfo this_build(const std::string& git_rev) {
  BuildInfo b;
  b.git_rev = git_rev;
#if defined(__clang__)
  b.compiler = "Clang " __clang_version__;
#elif defined(__GNUC__)
  b.compiler = "GCC " __VERSION__;
#else
  b.compiler = "unknown";
#endif
#ifdef NDEBUG
  b.build_type = "Release";
#else
  b.build_type = "Debug";
#endif
  std::string simd;
#ifdef __AVX2__
  simd += "AVX2 ";
#endif
#ifdef __FMA__
  simd += "FMA ";
#endif
#ifdef __AVX512F__
  simd += "AVX512F ";
#endif
  simd += "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." +
          std::to_string(EIGEN_MAJOR_VERSION) + "." + std::to_string(EIGEN_MINOR_VERSION);
  b.simd = simd;
  b.cpu = cpu_name();
#ifdef __GLIBC__
  b.libc = std::string("glibc ") + gnu_get_libc_version();
#else
  b.libc = "unknown";
#endif
  return b;
}

}  // namespace gear::reports
