// placeholder until this subcommand lands; it refuses to run rather than pretend
#include <stdexcept>

#include "cli/commands.h"

namespace gear::cli {
void add_train(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "(not built yet)");
  cmd->callback([] { throw std::runtime_error("'train' is not implemented yet"); });
}
}  // namespace gear::cli
