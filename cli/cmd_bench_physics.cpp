// placeholder until this subcommand lands; it refuses to run rather than pretend
#include <stdexcept>

#include "cli/commands.h"

namespace gear::cli {
void add_bench_physics(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("physics", "(not built yet)");
  cmd->callback([] { throw std::runtime_error("'bench physics' is not implemented yet"); });
}
}  // namespace gear::cli
