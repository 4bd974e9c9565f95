// placeholder until this subcommand lands; it refuses to run rather than pretend
#include <stdexcept>

#include "cli/commands.h"

namespace gear::cli {
void add_variants(CLI::App& app) {
  auto* cmd = app.add_subcommand("variants", "(not built yet)");
  cmd->callback([] { throw std::runtime_error("'variants' is not implemented yet"); });
}
}  // namespace gear::cli
