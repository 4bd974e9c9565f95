// An exported C actor (c_export.h) compiled as a shared object, flown as a harness
// Policy: the closed-loop check that the header behaves as the agent it came from.
// `gear eval --policy c:FILE.so` reaches it.
#pragma once
#include <memory>
#include <string>

#include "harness/policy.h"

namespace gear::deploy {

struct CPolicyInfo {
  std::string variant;        // gear_policy_variant()
  std::string source_sha256;  // gear_policy_source_sha256()
};

// loads FILE.so (built from gear export's gear_policy.c); throws std::runtime_error naming
// the file when it cannot be opened or lacks the gear_policy_* entry points
std::unique_ptr<harness::Policy> load_c_policy(const std::string& so_path, CPolicyInfo* info);

}  // namespace gear::deploy
