// Subcommands of the gear executable; one cmd_<name>.cpp file each.
#pragma once
#include <CLI/CLI.hpp>
#include <string>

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

// option checks: a value that must not be empty (--out "" would otherwise run the whole
// job before failing), and a row label that goes into Markdown tables and CSV (printable
// characters, no '|')
inline const CLI::Validator kNonEmpty(
    [](std::string& v) { return v.empty() ? std::string("must not be empty") : std::string(); }, "", "NONEMPTY");
inline const CLI::Validator kLabel(
    [](std::string& v) {
      if (v.empty()) return std::string("must not be empty");
      if (v.size() > 100) return std::string("is longer than 100 characters");
      for (const char c : v)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f || c == '|')
          return std::string("must not hold control characters or '|' (it is a Markdown table cell)");
      return std::string();
    },
    "", "LABEL");

// the build's git revision (recorded in every result file)
const char* git_rev();

}  // namespace gear::cli
