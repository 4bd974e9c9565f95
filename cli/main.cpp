// gear: one executable, one subcommand per job. Errors print one clear line "gear: error: ..."
// and exit 1 (bad input, failures) or 2 (usage: unknown subcommand or flag, malformed value).
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"gear: multi-task drone aerobatics by exploiting geometric symmetries"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("gear ") + gear::cli::git_rev());

  auto* bench = app.add_subcommand("bench", "throughput benchmarks (JSON on the last line)");
  bench->require_subcommand(1);
  gear::cli::add_bench_physics(*bench);
  gear::cli::add_bench_nn(*bench);
  gear::cli::add_bench_train(*bench);
  gear::cli::add_bench_export(*bench);
  gear::cli::add_eval(app);
  gear::cli::add_variants(app);
  gear::cli::add_train(app);
  gear::cli::add_fly(app);
  gear::cli::add_render(app);
  gear::cli::add_ablate(app);
  gear::cli::add_quality(app);
  gear::cli::add_export(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version: CLI11 prints them, exit 0
  } catch (const CLI::ParseError& e) {
    // a usage error: one line in the house format, exit 2 (runtime errors exit 1)
    std::cerr << "gear: error: " << e.what() << " (gear --help, or gear SUBCOMMAND --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gear: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
