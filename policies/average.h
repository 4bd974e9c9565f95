// Weight averaging of agent files (docs/training.md, candidate 4): the uniform average of
// K saved agents of one variant — parameters θ, observation-normaliser statistics and
// Adam moments — as one agent. Meant for snapshots of one training run, whose weights lie
// close together; averaging unrelated networks gives a valid file and a useless policy.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "policies/agent.h"

namespace gear::policies {

// loads every path and averages them; throws std::runtime_error naming the file and the
// field that differs from the first file (variant, config) or is unreadable; an empty
// list is refused
std::unique_ptr<Agent> average_agents(const std::vector<std::string>& paths);

}  // namespace gear::policies
