// Build provenance recorded in every result file.
#include <Eigen/Core>
#include <string>

#include "reports/eval_report.h"

namespace gear::reports {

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
  return b;
}

}  // namespace gear::reports
