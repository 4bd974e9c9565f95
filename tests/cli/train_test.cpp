// End-to-end tests of cli/cmd_train.cpp's warm start: gear train --init POLICY starts
// from the policy's weights (its Gaussian σ shows in the first log row), records the
// policy and its sha256 in config.json, and refuses a policy of another variant or of
// other sizes with an error naming the file, exit 1 and no run directory.
#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "gear_cli.h"

namespace {

using namespace gear_cli_test;
using nlohmann::json;

class TrainInit : public GearCli {
 protected:
  // the tiny hover config of the trainer tests; lr 1e-12 keeps the weights as loaded
  fs::path config(bool frozen, int film_hidden = 16) {
    json c = json::parse(slurp(kSrc + "/policies/configs/hover_smoke.json"));
    if (frozen) c["lr"] = {{"schedule", "constant"}, {"initial", 1e-12}, {"min", 1e-12}};
    c["agent"]["film_hidden"] = film_hidden;
    const fs::path p = tmp / (std::string(frozen ? "frozen" : "learn") + std::to_string(film_hidden) + ".json");
    std::ofstream(p) << c.dump(2);
    return p;
  }

  GearRun train(const fs::path& cfg, const fs::path& out, const std::string& extra = "",
                const std::string& variant = "mlp-multihead-film") {
    return gear("train --variant " + variant + " --config '" + cfg.string() + "' --steps 8192 --threads 1 --out '" +
                out.string() + "' " + extra);
  }

  std::vector<double> action_std(const fs::path& run) { return csv_column(run / "train_log.csv", "action_std"); }

  std::string sha256sum(const fs::path& p) {
    const std::string cmd = "sha256sum '" + p.string() + "'";
    FILE* f = ::popen(cmd.c_str(), "r");
    std::array<char, 65> buf{};
    const std::size_t n = f ? std::fread(buf.data(), 1, 64, f) : 0;
    if (f) ::pclose(f);
    return std::string(buf.data(), n);
  }
};

TEST_F(TrainInit, StartsFromThePolicyAndRecordsIt) {
  const fs::path a = tmp / "a", b = tmp / "b", fresh = tmp / "fresh";
  ASSERT_EQ(train(config(false), a).rc, 0);
  const GearRun rb = train(config(true), b, "--init '" + (a / "policy").string() + "'");
  ASSERT_EQ(rb.rc, 0) << rb.err;
  ASSERT_EQ(train(config(true), fresh).rc, 0);

  const std::vector<double> sa = action_std(a), sb = action_std(b), sf = action_std(fresh);
  ASSERT_EQ(sa.size(), 2u);
  ASSERT_EQ(sb.size(), 2u);
  ASSERT_EQ(sf.size(), 2u);
  EXPECT_NEAR(sf[0], std::exp(-0.5), 1e-5);  // fresh weights: init_log_std
  EXPECT_GT(std::abs(sa[1] - sa[0]), 1e-4);  // a's σ moved while it learned
  // b starts where a ended (σ is a trained parameter), and lr 1e-12 keeps it there
  EXPECT_GT(std::abs(sb[0] - sf[0]), 1e-4) << "b started from fresh weights";
  EXPECT_NEAR(sb[0], sb[1], 1e-9);

  const json rec = json::parse(slurp(b / "config.json"));
  EXPECT_EQ(rec.at("init").at("policy"), (a / "policy").string());
  EXPECT_EQ(rec.at("init").at("sha256"), sha256sum(a / "policy"));
  EXPECT_FALSE(json::parse(slurp(a / "config.json")).contains("init"));
}

TEST_F(TrainInit, RefusesAnotherVariantOrOtherSizes) {
  const fs::path a = tmp / "a";
  ASSERT_EQ(train(config(false), a).rc, 0);
  const std::string init = "--init '" + (a / "policy").string() + "'";

  const GearRun wrong_variant = train(config(false), tmp / "v", init, "mlp-film");
  EXPECT_EQ(wrong_variant.rc, 1);
  EXPECT_NE(wrong_variant.err.find((a / "policy").string()), std::string::npos) << wrong_variant.err;
  EXPECT_FALSE(fs::exists(tmp / "v"));

  const GearRun wrong_size = train(config(false, 8), tmp / "s", init);
  EXPECT_EQ(wrong_size.rc, 1);
  EXPECT_NE(wrong_size.err.find((a / "policy").string()), std::string::npos) << wrong_size.err;
  EXPECT_NE(wrong_size.err.find("film_hidden"), std::string::npos) << wrong_size.err;
  EXPECT_FALSE(fs::exists(tmp / "s"));

  // refused by the option parser itself (a --resume without a checkpoint fails anyway)
  const GearRun with_resume = train(config(false), tmp / "r", init + " --resume");
  EXPECT_NE(with_resume.rc, 0);
  EXPECT_NE(with_resume.err.find("excludes"), std::string::npos) << with_resume.err;
}

// gear curves averages seeds of one experiment: logs of two variants (or two recipes) are
// refused with both named; seeds of one variant and recipe are fine
TEST_F(GearCli, CurvesRefuseLogsOfDifferentVariants) {
  const GearRun mixed = gear("curves --log policies/mlp-film/seed1/train_log.csv --log "
                             "policies/mlp-backbone/seed1/train_log.csv --out '" + (tmp / "c").string() + "'");
  EXPECT_EQ(mixed.rc, 1);
  EXPECT_NE(mixed.err.find("is mlp-backbone with recipe"), std::string::npos) << mixed.err;
  EXPECT_NE(mixed.err.find("is mlp-film with recipe"), std::string::npos) << mixed.err;
  EXPECT_FALSE(fs::exists(tmp / "c"));
  fs::create_directories(tmp / "bare");
  fs::copy_file(kSrc + "/policies/mlp-film/seed1/train_log.csv", tmp / "bare" / "train_log.csv");
  const GearRun bare = gear("curves --log '" + (tmp / "bare" / "train_log.csv").string() +
                            "' --log policies/mlp-film/seed1/train_log.csv --out '" + (tmp / "c").string() + "'");
  EXPECT_EQ(bare.rc, 1);
  EXPECT_NE(bare.err.find("no config.json beside it"), std::string::npos) << bare.err;
  // one variant, two recipes
  for (const char* d : {"r1", "r2"}) {
    fs::create_directories(tmp / d);
    fs::copy_file(kSrc + "/policies/mlp-film/seed1/train_log.csv", tmp / d / "train_log.csv");
    json cfg = json::parse(slurp(kSrc + "/policies/mlp-film/seed1/config.json"));
    if (std::string(d) == "r2") cfg["config_sha256"] = std::string(64, 'a');
    std::ofstream(tmp / d / "config.json") << cfg.dump();
  }
  const GearRun recipes = gear("curves --log '" + (tmp / "r1" / "train_log.csv").string() + "' --log '" +
                               (tmp / "r2" / "train_log.csv").string() + "' --out '" + (tmp / "c").string() + "'");
  EXPECT_EQ(recipes.rc, 1);
  EXPECT_NE(recipes.err.find("(sha256 aaaaaaaaaaaa)"), std::string::npos) << recipes.err;
  // two seeds of one variant and recipe (copies of one committed run, so that the campaign
  // re-publishing a seed with a new recipe cannot change what this test sees)
  fs::create_directories(tmp / "r3");
  fs::copy_file(tmp / "r1" / "train_log.csv", tmp / "r3" / "train_log.csv");
  fs::copy_file(tmp / "r1" / "config.json", tmp / "r3" / "config.json");
  const GearRun seeds = gear("curves --log '" + (tmp / "r1" / "train_log.csv").string() + "' --log '" +
                             (tmp / "r3" / "train_log.csv").string() + "' --out '" + (tmp / "c").string() + "'");
  EXPECT_EQ(seeds.rc, 0) << seeds.err;
  // --out: a curves folder again is fine; a folder with anyone's other files, or a file, not
  const std::string one = "curves --log '" + (tmp / "r1" / "train_log.csv").string() + "' --out '";
  EXPECT_EQ(gear(one + (tmp / "c").string() + "'").rc, 0);
  fs::create_directories(tmp / "mine");
  std::ofstream(tmp / "mine" / "notes.txt") << "keep";
  const GearRun foreign = gear(one + (tmp / "mine").string() + "'");
  EXPECT_EQ(foreign.rc, 1);
  EXPECT_NE(foreign.err.find("holds notes.txt, not only training curves"), std::string::npos) << foreign.err;
  EXPECT_FALSE(fs::exists(tmp / "mine" / "diagnostics.png"));
  const GearRun file = gear(one + (tmp / "mine" / "notes.txt").string() + "'");
  EXPECT_EQ(file.rc, 1);
  EXPECT_NE(file.err.find("notes.txt: not a folder"), std::string::npos) << file.err;
}

}  // namespace
