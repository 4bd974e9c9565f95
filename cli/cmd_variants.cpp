// gear variants: the ablation variants (SPEC §6), the ten Table I rows first, then extras.
#include <iomanip>
#include <iostream>

#include "cli/commands.h"
#include "policies/agent.h"

namespace gear::cli {
void add_variants(CLI::App& app) {
  auto* cmd = app.add_subcommand("variants", "list the network variants (the ten Table I rows first)");
  cmd->callback([] {
    bool extras = false;
    std::cout << "Table I variants:\n";
    for (const auto& v : policies::variants()) {
      if (!v.in_paper && !extras) {
        std::cout << "extras:\n";
        extras = true;
      }
      std::cout << "  " << std::left << std::setw(26) << v.name << v.description << "\n";
    }
  });
}
}  // namespace gear::cli
