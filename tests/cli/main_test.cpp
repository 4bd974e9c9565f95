// End-to-end tests of cli/main.cpp's conventions: usage errors (unknown subcommand or
// flag, a malformed value) print one "gear: error:" line and exit 2; --help and --version
// exit 0; runtime errors exit 1.
#include <algorithm>
#include <utility>

#include "gear_cli.h"

namespace {

using namespace gear_cli_test;

class Main : public GearCli {};

TEST_F(Main, UsageErrorsExitTwoWithOneLine) {
  for (const std::string& args : {std::string("nosuch"), std::string("eval --episodes abc --policy geometric "
                                                                      "--scenario scenarios/smoke/hover.json --out x"),
                                  std::string("train --threads 1000 --variant mlp-film --out x"),
                                  std::string("eval --seed -1 --policy geometric --scenario scenarios/smoke/hover.json --out x"),
                                  std::string("eval --seed 18446744073709551616 --policy geometric --scenario "
                                              "scenarios/smoke/hover.json --out x"),
                                  std::string("eval --episodes -1 --policy geometric --scenario scenarios/smoke/hover.json --out x"),
                                  std::string("fly --threads -1 --policy geometric --sequence "
                                              "scenarios/sequences/combo.json --out x")}) {
    const GearRun r = gear(args);
    EXPECT_EQ(r.rc, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("gear: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    // the message quotes the value it refuses
    for (const char* v : {"abc", "1000", "18446744073709551616"})
      if (args.find(std::string(" ") + v + " ") != std::string::npos) {
        EXPECT_NE(r.err.find(v), std::string::npos) << r.err;
      }
    if (args.find(" -1 ") != std::string::npos) {
      EXPECT_NE(r.err.find("-1"), std::string::npos) << r.err;
    }
  }
  EXPECT_FALSE(fs::exists(kSrc + "/x"));
}

// out-of-range flag values are usage errors naming the flag and a readable range (no
// DBL_MAX spelled out), before anything is allocated
TEST_F(Main, OutOfRangeValuesNameTheFlagAndTheRange) {
  for (const std::string& args :
       {std::string("bench nn --variant mlp-film --hidden 100000000 --seconds 0.05"),
        std::string("bench nn --variant mlp-film --batch 0"), std::string("bench nn --variant mlp-film --seconds inf"),
        std::string("bench physics --envs 2000000000 --seconds 0.2"),
        std::string("bench physics --seconds inf"),  // would never end
        std::string("eval --policy geometric --scenario scenarios/smoke/hover.json --record 101 --out x"),
        std::string("fly --policy geometric --sequence scenarios/sequences/combo.json --record 1001 --out x"),
        std::string("eval --policy geometric --scenario scenarios/smoke/hover.json --episodes 10000001 --out x"),
        std::string("bench train --variant mlp-film --seconds 1e999"),
        std::string("quality --run x --scenario scenarios/smoke/hover.json --episodes 0 --out y"),
        std::string("fly --policy geometric --sequence scenarios/sequences/combo.json --record -2 --out x")}) {
    const GearRun r = gear(args);
    EXPECT_EQ(r.rc, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_LT(r.err.size(), 200u) << r.err;
    EXPECT_EQ(r.err.find("179769"), std::string::npos) << r.err;
  }
  EXPECT_NE(gear("bench nn --variant mlp-film --hidden 100000000").err.find("--hidden"), std::string::npos);
  EXPECT_FALSE(fs::exists(kSrc + "/x"));
}

// a file that is not there is bad input (exit 1) naming the flag, not a usage error
TEST_F(Main, MissingInputFilesExitOneNamingTheFlag) {
  const std::string none = (tmp / "none").string();
  for (const auto& [args, flag] : std::vector<std::pair<std::string, std::string>>{
           {"fly --policy geometric --sequence " + none + " --out " + (tmp / "o").string(), "--sequence"},
           {"fly --policy geometric --sequence scenarios/sequences/combo.json --manual-times " + none + " --out " +
                (tmp / "o").string(),
            "--manual-times"},
           {"render --trajectory " + none + " --out " + (tmp / "o").string(), "--trajectory"},
           {"train --variant mlp-film --init " + none + " --out " + (tmp / "o").string(), "--init"},
           {"curves --log " + none + " --out " + (tmp / "o").string(), "--log"}}) {
    const GearRun r = gear(args);
    EXPECT_EQ(r.rc, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("gear: error: " + flag + " " + none + ": no such file"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(tmp / "o")) << args;
  }
}

// the message names what is wrong: the unknown subcommand (with the choices), the unknown
// flag even when a required one is missing too
TEST_F(Main, UsageErrorsNameTheCulprit) {
  const GearRun sub = gear("nosuch");
  EXPECT_EQ(sub.rc, 2);
  EXPECT_NE(sub.err.find("unknown subcommand 'nosuch' (one of: bench, eval"), std::string::npos) << sub.err;
  const GearRun flag = gear("eval --bogus");
  EXPECT_EQ(flag.rc, 2);
  EXPECT_NE(flag.err.find("unknown option or argument '--bogus'"), std::string::npos) << flag.err;
  EXPECT_EQ(flag.err.find("--policy"), std::string::npos) << flag.err;
}

// --help shows defaults readably and cites nothing outside the repository
TEST_F(Main, HelpIsReadable) {
  for (const char* c : {"", "eval", "check", "train", "fly", "render", "ablate eval", "ablate train", "export",
                        "variants", "curves", "quality", "bench physics"}) {
    const GearRun r = gear(std::string(c) + " --help");
    EXPECT_EQ(r.rc, 0) << c;
    EXPECT_EQ(r.out.find("{false}"), std::string::npos) << c << "\n" << r.out;
    EXPECT_EQ(r.out.find("{true}"), std::string::npos) << c << "\n" << r.out;
    EXPECT_EQ(r.out.find("SPEC"), std::string::npos) << c << "\n" << r.out;
  }
}

// threads that cannot be created (here: 256 thread stacks of 8 MB do not fit a 1.5 GB
// address space) end with a message and exit 1, not a hang in the pool's constructor
TEST_F(Main, ThreadsThatCannotStartAreAnErrorNotAHang) {
  const GearRun r = gear_with("ulimit -v 1500000 && timeout 60 '" + kGear + "'",
                              "train --variant mlp-backbone --config policies/configs/hover_smoke.json "
                              "--threads 256 --steps 8192 --out '" + (tmp / "t").string() + "'");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("gear: error: cannot start 256 worker threads"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "t" / "policy"));
}

TEST_F(Main, HelpAndVersionExitZeroRuntimeErrorsOne) {
  EXPECT_EQ(gear("--help").rc, 0);
  EXPECT_EQ(gear("--version").rc, 0);
  EXPECT_EQ(gear("train --help").rc, 0);
  const GearRun r = gear("eval --policy geometric --scenario nope.json --out '" + (tmp / "o").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(r.err.rfind("gear: error: ", 0), 0u) << r.err;
}

}  // namespace
