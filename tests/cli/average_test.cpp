// Tests of cli/cmd_average.cpp: gear average as a person runs it — the averaged agent and
// its provenance record (inputs with sha256, git revision), and bad input (one file,
// another variant, --out one of the inputs): one "gear: error:" line, exit 1, nothing
// written and the inputs untouched.
#include <sys/stat.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "gear_cli.h"

namespace gear_cli_test {
namespace {

using Average = GearCli;

const std::string kFilm1 = "policies/mlp-film/seed1/policy", kFilm2 = "policies/mlp-film/seed2/policy";

TEST_F(Average, WritesTheAgentAndItsRecord) {
  const std::string out = (tmp / "avg.policy").string();
  const auto r = gear("average --policy " + kFilm1 + " --policy " + kFilm2 + " --out " + out);
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  const auto rec = nlohmann::json::parse(slurp(out + ".json"));
  EXPECT_EQ(rec.at("variant"), "mlp-film");
  ASSERT_EQ(rec.at("inputs").size(), 2u);
  EXPECT_EQ(rec.at("inputs")[1].at("path"), kFilm2);
  EXPECT_EQ(rec.at("inputs")[1].at("sha256").get<std::string>().size(), 64u);
  EXPECT_FALSE(rec.at("git_rev").get<std::string>().empty());
  // the average is a policy gear flies
  const auto e = gear("eval --policy " + out + " --scenario scenarios/smoke/hover.json --episodes 4 --threads 2 "
                      "--no-plots --out " + (tmp / "eval").string());
  EXPECT_EQ(e.rc, 0) << e.err;
}

TEST_F(Average, BadInputWritesNothing) {
  const std::string out = (tmp / "avg.policy").string();
  const std::string copy = (tmp / "copy.policy").string();
  fs::copy_file(kSrc + "/" + kFilm1, copy);
  const std::string before = slurp(copy);
  for (const std::string& args :
       {"--policy " + kFilm1 + " --out " + out,
        "--policy " + kFilm1 + " --policy policies/mlp-backbone/seed1/policy --out " + out,
        "--policy " + kFilm1 + " --policy " + (tmp / "none").string() + " --out " + out}) {
    const auto r = gear("average " + args);
    EXPECT_EQ(r.rc, 1) << args;
    EXPECT_EQ(r.err.rfind("gear: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
    EXPECT_FALSE(fs::exists(out + ".json")) << args;
  }
  const auto variant = gear("average --policy " + kFilm1 + " --policy policies/mlp-backbone/seed1/policy --out " + out);
  EXPECT_NE(variant.err.find("field 'variant'"), std::string::npos) << variant.err;
  const auto self = gear("average --policy " + copy + " --policy " + kFilm2 + " --out " + copy);
  EXPECT_EQ(self.rc, 1);
  EXPECT_NE(self.err.find("is one of the --policy files"), std::string::npos) << self.err;
  EXPECT_EQ(slurp(copy), before);
  // --out is replaced by rename: a link, a FIFO or someone's file are refused, untouched
  std::ofstream(tmp / "notes.txt") << "mine";
  fs::create_symlink(copy, tmp / "link.policy");
  ASSERT_EQ(::mkfifo((tmp / "fifo").c_str(), 0644), 0);
  for (const std::string& name : {"notes.txt", "link.policy", "fifo"}) {
    const auto r = gear("average --policy " + kFilm1 + " --policy " + kFilm2 + " --out " + (tmp / name).string());
    EXPECT_EQ(r.rc, 1) << name;
    EXPECT_EQ(r.err.rfind("gear: error: --out " + (tmp / name).string(), 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists((tmp / name).string() + ".json")) << name;
  }
  EXPECT_EQ(slurp(tmp / "notes.txt"), "mine");
  EXPECT_TRUE(fs::is_symlink(tmp / "link.policy"));
  EXPECT_TRUE(fs::is_fifo(tmp / "fifo"));
  EXPECT_EQ(slurp(copy), before);
}

}  // namespace
}  // namespace gear_cli_test
