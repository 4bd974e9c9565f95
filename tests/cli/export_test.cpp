// Tests of cli/cmd_export.cpp: gear export as a person runs it — the closed loop (the
// exported C actor built as a shared object and flown by gear eval --policy c:FILE.so
// gives the same successes as the agent file on the smoke suite), the ONNX file, and bad
// input (missing or corrupt policy, unknown format, --out a file): one "gear: error:"
// line, exit non-zero, nothing written.
#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "gear_cli.h"

namespace gear_cli_test {
namespace {

const std::string kGearPolicy = "policies/emlp-multihead-film/policy";

using Export = GearCli;

TEST_F(Export, CActorFliesAsTheAgentDoes) {
  const fs::path dir = tmp / "c";
  auto r = gear("export --policy " + kGearPolicy + " --format c --out " + dir.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("weights:"), std::string::npos);
  ASSERT_TRUE(fs::exists(dir / "gear_policy.h"));
  const std::string so = (tmp / "policy.so").string();
  ASSERT_EQ(std::system(("cc -std=c99 -O2 -fPIC -shared -o " + so + " " + (dir / "gear_policy.c").string() +
                         " -lm").c_str()),
            0);
  std::string scen;
  for (const char* t : {"hover", "flip", "roll", "rotate"})
    scen += std::string(" --scenario scenarios/smoke/") + t + ".json";
  r = gear("eval --policy " + kGearPolicy + " --policy c:" + so + scen +
           " --episodes 64 --threads 2 --no-plots --out " + (tmp / "eval").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(tmp / "eval" / "results.json"));
  std::map<std::string, int> agent, exported;
  for (const auto& row : j.at("results")) {
    const bool c_export = row.at("policy").get<std::string>().rfind("c:", 0) == 0;
    (c_export ? exported : agent)[row.at("task").get<std::string>()] = row.at("successes").get<int>();
    EXPECT_EQ(row.at("variant"), "emlp-multihead-film");
  }
  ASSERT_EQ(agent.size(), 4u);
  EXPECT_EQ(agent, exported);
  int total = 0;
  for (const auto& [task, n] : agent) total += n;
  EXPECT_GT(total, 4 * 64 / 2);  // the check flies real maneuvers, not all crashes
}

TEST_F(Export, OnnxFileIsWritten) {
  auto r = gear("export --policy " + kGearPolicy + " --format onnx --out " + (tmp / "o").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_GT(fs::file_size(tmp / "o" / "gear_policy.onnx"), 10000u);
}

TEST_F(Export, BenchCompilesAndCountsActions) {
  const auto r = gear("bench export --policy " + kGearPolicy + " --seconds 0.3 --repeats 3");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.rfind('{')));
  EXPECT_EQ(j.at("variant"), "emlp-multihead-film");
  EXPECT_EQ(j.at("repeats"), 3);
  EXPECT_GT(j.at("actions_per_s_median").get<double>(), 0);
  EXPECT_EQ(gear("bench export --policy " + kGearPolicy + " --repeats 0").rc, 1);
  EXPECT_GT(j.at("header_const_bytes").get<long long>(), 4 * 1000);
  // a compiler that is not there: one error line that carries the reason
  const auto cc = gear("bench export --policy " + kGearPolicy + " --cc /nonexistent/cc --seconds 0.1 --repeats 1");
  EXPECT_EQ(cc.rc, 1);
  EXPECT_EQ(std::count(cc.err.begin(), cc.err.end(), '\n'), 1) << cc.err;
  EXPECT_NE(cc.err.find("compiling the exported header failed"), std::string::npos) << cc.err;
  EXPECT_NE(cc.err.find("/nonexistent/cc: No such file or directory)"), std::string::npos) << cc.err;
  // the flags are the compiler's words, not a shell's: a ';' starts no second command
  const fs::path mark = tmp / "injected";
  const auto semi = gear("bench export --policy " + kGearPolicy + " --cflags '-O2; touch " + mark.string() +
                         "; #' --seconds 0.1 --repeats 1");
  EXPECT_EQ(semi.rc, 1);
  EXPECT_EQ(std::count(semi.err.begin(), semi.err.end(), '\n'), 1) << semi.err;
  EXPECT_FALSE(fs::exists(mark));
}

TEST_F(Export, BadInputWritesNothing) {
  std::ofstream(tmp / "corrupt.policy") << "{ not a policy";
  std::ofstream(tmp / "file") << "x";
  const fs::path out = tmp / "out";
  for (const std::string& args :
       {"--policy nope.policy --out " + out.string(), "--policy " + (tmp / "corrupt.policy").string() + " --out " + out.string(),
        "--policy " + kGearPolicy + " --format tflite --out " + out.string(),
        "--policy " + kGearPolicy + " --out " + (tmp / "file").string(),
        "--policy " + kGearPolicy + " --out " + (tmp / "file" / "sub").string(),
        "--policy " + kGearPolicy + " --airframe boat --out " + out.string()}) {
    SCOPED_TRACE(args);
    const auto r = gear("export " + args);
    EXPECT_EQ(r.rc, 1);
    EXPECT_EQ(r.err.rfind("gear: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(slurp(tmp / "file"), "x");
  }
  const auto sub = gear("export --policy " + kGearPolicy + " --out " + (tmp / "file" / "sub").string());
  EXPECT_NE(sub.err.find("--out " + (tmp / "file" / "sub").string() + ": cannot create the directory"),
            std::string::npos)
      << sub.err;
  const auto r = gear("eval --policy c:" + (tmp / "file").string() +
                      " --scenario scenarios/smoke/hover.json --out " + out.string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("cannot load the shared object"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace gear_cli_test
