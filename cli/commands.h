// Subcommands of the gear executable; one cmd_<name>.cpp file each.
#pragma once
#include <CLI/CLI.hpp>

namespace gear::cli {

void add_bench_physics(CLI::App& bench);  // gear bench physics
void add_bench_nn(CLI::App& bench);       // gear bench nn
void add_bench_train(CLI::App& bench);    // gear bench train
void add_eval(CLI::App& app);             // gear eval
void add_variants(CLI::App& app);         // gear variants
void add_train(CLI::App& app);            // gear train
void add_fly(CLI::App& app);              // gear fly
void add_render(CLI::App& app);           // gear render
void add_ablate(CLI::App& app);           // gear ablate train / eval
void add_quality(CLI::App& app);          // gear quality
void add_export(CLI::App& app);           // gear export
void add_bench_export(CLI::App& bench);   // gear bench export
void add_average(CLI::App& app);          // gear average

// the build's git revision (recorded in every result file)
const char* git_rev();

}  // namespace gear::cli
