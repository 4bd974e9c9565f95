// gear: one executable, one subcommand per job. Errors print one clear line "gear: error: ..."
// and exit 1 (bad input, failures) or 2 (usage: unknown subcommand or flag, malformed value).
// Under mpirun (docs/scaling.md) rank 0 speaks for the job: the other ranks' stdout is
// dropped, and an error on any rank ends every rank with a non-zero exit.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>
#include <set>
#include <string>
#include <thread>

#include "cli/commands.h"
#include "comm/comm.h"

namespace {

// the subcommands that split their work over MPI ranks; the others would race for the
// same output files, so a job of several ranks is refused for them
void check_ranks(int argc, char** argv) {
  if (gear::comm::size() == 1) return;
  const std::string a = argc > 1 ? argv[1] : "", b = argc > 2 ? argv[2] : "";
  if (a == "eval" || a == "check" || a == "train" || (a == "ablate" && (b == "eval" || b == "train")))
    return;
  throw std::runtime_error("mpirun -np " + std::to_string(gear::comm::size()) + ": gear " + a +
                           " runs in one process (ranks split: eval, check, train, ablate eval, "
                           "ablate train)");
}

// one line from rank 0; another rank's error is printed after a pause, so that when every
// rank fails alike (bad input) rank 0's abort ends the job before the copies appear
[[noreturn]] void fail(const std::string& what, int code) {
  if (gear::comm::size() > 1 && gear::comm::rank() != 0) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    std::cerr << "gear: error: rank " << gear::comm::rank() << ": " << what << "\n";
  } else {
    std::cerr << "gear: error: " << what << "\n";
  }
  std::cerr.flush();
  gear::comm::abort(code);
}

}  // namespace

int main(int argc, char** argv) {
  gear::comm::init(&argc, &argv);
  // ablate train: every rank reports its own runs
  const bool own_progress = argc > 2 && std::string(argv[1]) == "ablate" && std::string(argv[2]) == "train";
  if (gear::comm::rank() != 0 && !own_progress && !std::freopen("/dev/null", "w", stdout))
    std::cerr << "gear: warning: rank " << gear::comm::rank() << " cannot silence stdout\n";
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
  gear::cli::add_average(app);

  try {
    check_ranks(argc, argv);
    // "gear nosuch": name it (CLI11 would only say that a subcommand is required)
    if (argc > 1 && argv[1][0] != '-') {
      std::string names;
      bool known = false;
      for (const auto* sub : app.get_subcommands({})) {
        known = known || sub->get_name() == argv[1];
        names += (names.empty() ? "" : ", ") + sub->get_name();
      }
      if (!known) fail(std::string("unknown subcommand '") + argv[1] + "' (one of: " + names + ")", 2);
    }
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    const int rc = app.exit(e);  // --help, --version: CLI11 prints them, exit 0
    gear::comm::finalize();
    return rc;
  } catch (const CLI::ParseError& e) {
    // a usage error: one line in the house format, exit 2 (runtime errors exit 1). CLI11
    // checks required options before unknown ones: name the unknown one first
    std::string what = e.what();
    if (const auto extra = app.remaining(true); !extra.empty()) {
      what = "unknown option or argument";
      for (const auto& x : extra) what += " '" + x + "'";
    }
    fail(what + " (gear --help, or gear SUBCOMMAND --help)", 2);
  } catch (const std::exception& e) {
    fail(e.what(), 1);
  }
  gear::comm::finalize();
  return 0;
}
