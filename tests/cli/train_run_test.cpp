// End-to-end tests of cli/train_run.cpp's staged recipes: `gear train` with a stages list
// runs each stage from the previous one's policy and writes the whole run's log, policy and
// snapshots; a recipe's `select` makes the run's policy the best of the chosen stage's
// snapshots and the final policy on its scenarios; --resume continues across a stage
// boundary and inside a stage with the rows of the uninterrupted run; a malformed recipe or an --init/--steps that makes no sense with
// one is refused naming the file and key, with nothing written. Interruptions of a plain
// run: SIGINT saves the policy and exits 1 naming the checkpoint; a run stopped before its
// first checkpoint resumes by starting again; a crash between the two renames of the
// checkpoint swap resumes from checkpoint.old; a resumed run takes the snapshot that fell due
// between its checkpoint's last log row and the checkpoint. What --out and --resume refuse: a folder
// holding other files, the working directory, a parent that is a file, a --config other
// than the run's own or changed since its start, a run another gear train holds.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

#include "gear_cli.h"

namespace {

using namespace gear_cli_test;
using nlohmann::json;

class TrainStages : public GearCli {
 protected:
  // hover_smoke split into two stages of 2 iterations (4096 steps each), checkpoint every one
  fs::path recipe(const json& patch = json::object()) {
    json c = json::parse(slurp(kSrc + "/policies/configs/hover_smoke.json"));
    c.erase("total_steps");
    c["checkpoint_every"] = 1;
    c["stages"] = {{{"name", "base"}, {"total_steps", 8192}},
                   {{"name", "tune"}, {"total_steps", 8192}, {"ppo", {{"gamma", 0.99}}}, {"agent", {{"mirror", true}}}}};
    c.merge_patch(patch);
    const fs::path p = tmp / "recipe.json";
    std::ofstream(p) << c.dump(2);
    return p;
  }
  GearRun train(const fs::path& cfg, const fs::path& out, const std::string& extra = "") {
    return gear("train --variant mlp-multihead-film --config '" + cfg.string() + "' --threads 1 --out '" +
                out.string() + "' " + extra);
  }
  // rows of a train_log.csv without the timing columns
  std::vector<std::string> deterministic_rows(const fs::path& log) {
    std::istringstream in(slurp(log));
    std::string line, cell;
    std::getline(in, line);
    std::vector<bool> timing;
    for (std::istringstream h(line); std::getline(h, cell, ',');)
      timing.push_back(cell == "wall_s" || cell == "sps" || cell == "rollout_s" || cell == "update_s" ||
                       cell == "cpu_s");
    std::vector<std::string> rows;
    while (std::getline(in, line)) {
      std::string kept;
      std::istringstream r(line);
      for (std::size_t i = 0; std::getline(r, cell, ','); ++i)
        if (i < timing.size() && !timing[i]) kept += cell + ",";
      rows.push_back(kept);
    }
    return rows;
  }
};

TEST_F(TrainStages, RunsEachStageFromThePreviousPolicy) {
  const fs::path a = tmp / "a";
  const GearRun r = train(recipe(), a, "--seed 3 --snapshots 2");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::exists(a / "policy"));
  EXPECT_TRUE(fs::exists(a / "curves"));
  EXPECT_EQ(slurp(a / "policy"), slurp(a / "stages/1-tune/policy"));

  const json rec = json::parse(slurp(a / "config.json"));
  ASSERT_EQ(rec.at("stages").size(), 2u);
  EXPECT_EQ(rec.at("seed"), 3);
  EXPECT_EQ(rec.at("total_steps"), 16384);
  EXPECT_EQ(rec["stages"][0]["train_config"]["seed"], 3);
  EXPECT_NE(rec["stages"][1]["train_config"]["seed"], 3);
  EXPECT_EQ(rec["stages"][1]["train_config"]["agent"]["mirror"], true);
  EXPECT_EQ(rec["stages"][0]["train_config"]["agent"]["mirror"], false);
  EXPECT_EQ(rec["stages"][1]["start"]["steps"], 8192);
  EXPECT_EQ(rec["stages"][1]["start"]["iteration"], 2);
  // the build and machine that made it, beside the revision
  EXPECT_EQ(rec.at("build").at("git_rev"), rec.at("git_rev"));
  for (const char* key : {"compiler", "simd", "cpu", "libc"})
    EXPECT_FALSE(rec.at("build").at(key).get<std::string>().empty()) << key;
  // the second stage started from the first one's policy, and says so
  const json tune = json::parse(slurp(a / "stages/1-tune/config.json"));
  EXPECT_EQ(tune.at("init").at("policy"), (a / "stages/0-base/policy").string());
  EXPECT_FALSE(json::parse(slurp(a / "stages/0-base/config.json")).contains("init"));

  // the whole run's log continues iteration, steps and wall time across the boundary
  EXPECT_EQ(csv_column(a / "train_log.csv", "iteration"), (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(csv_column(a / "train_log.csv", "steps"), (std::vector<double>{4096, 8192, 12288, 16384}));
  const std::vector<double> wall = csv_column(a / "train_log.csv", "wall_s");
  ASSERT_EQ(wall.size(), 4u);
  for (int i = 1; i < 4; ++i) EXPECT_GT(wall[i], wall[i - 1]);
  EXPECT_NEAR(wall[2] - wall[1], csv_column(a / "stages/1-tune/train_log.csv", "wall_s")[0], 1e-6);

  // snapshots at half and at the end of the whole run
  EXPECT_EQ(json::parse(slurp(a / "snapshots/snap1.json")).at("steps"), 8192);
  EXPECT_EQ(json::parse(slurp(a / "snapshots/snap1.json")).at("stage"), "base");
  EXPECT_EQ(json::parse(slurp(a / "snapshots/snap2.json")).at("steps"), 16384);
  EXPECT_EQ(slurp(a / "snapshots/snap2.policy"), slurp(a / "policy"));
  EXPECT_EQ(slurp(a / "snapshots/snap1.policy"), slurp(a / "stages/0-base/policy"));

  // snapshots are passive: the same run without them gives the same rows and policy
  const fs::path n = tmp / "no_snapshots";
  ASSERT_EQ(train(recipe(), n, "--seed 3").rc, 0);
  EXPECT_EQ(deterministic_rows(n / "train_log.csv"), deterministic_rows(a / "train_log.csv"));
  EXPECT_EQ(slurp(n / "policy"), slurp(a / "policy"));
}

TEST_F(TrainStages, SelectKeepsTheBestCandidateOnTheScenarios) {
  const json select = {{"scenarios", {kSrc + "/scenarios/smoke/hover.json"}}, {"episodes", 16}, {"snapshots", 4},
                       {"stage", "tune"}};
  const fs::path a = tmp / "a";
  const GearRun r = train(recipe({{"select", select}}), a, "--seed 3");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json rec = json::parse(slurp(a / "config.json"));
  EXPECT_EQ(rec.at("snapshots"), 4);
  EXPECT_EQ(rec.at("select").at("scenarios")[0].at("sha256").get<std::string>().size(), 64u);
  const json sel = json::parse(slurp(a / "selection.json"));
  // candidates: the tune stage's snapshots before the last (snap3 at 12288 steps; snap1 and
  // snap2 are base's), then the final policy
  const json& cands = sel.at("candidates");
  ASSERT_EQ(cands.size(), 2u);
  EXPECT_EQ(cands[0].at("k"), 3);
  EXPECT_EQ(cands[0].at("steps"), 12288);
  EXPECT_EQ(cands[1].at("policy"), "final");
  EXPECT_EQ(cands[1].at("steps"), 16384);
  EXPECT_EQ(cands[0].at("policy"), "snapshots/snap3.policy");
  const double m0 = cands[0].at("mean_success").get<double>(), m1 = cands[1].at("mean_success").get<double>();
  const std::size_t best = m0 > m1 ? 0 : 1;  // ties: the later
  EXPECT_EQ(sel.at("chosen").at("k"), cands[best].at("k"));
  EXPECT_EQ(slurp(a / "policy"), slurp(best == 0 ? a / "snapshots/snap3.policy" : a / "stages/1-tune/policy"));
  // what selection measured is what gear eval measures on the chosen policy
  const GearRun e = gear("eval --policy '" + (a / "policy").string() + "' --scenario " + kSrc +
                         "/scenarios/smoke/hover.json --episodes 16 --threads 1 --no-plots --out '" +
                         (tmp / "eval").string() + "'");
  ASSERT_EQ(e.rc, 0) << e.err;
  const json res = json::parse(slurp(tmp / "eval" / "results.json"));
  EXPECT_DOUBLE_EQ(res.at("results")[0].at("successes").get<double>() / 16.0,
                   cands[best].at("mean_success").get<double>());
  // the training is the run's without select: same rows, same last-stage policy
  const fs::path plain = tmp / "plain";
  ASSERT_EQ(train(recipe(), plain, "--seed 3").rc, 0);
  EXPECT_EQ(deterministic_rows(plain / "train_log.csv"), deterministic_rows(a / "train_log.csv"));
  EXPECT_EQ(slurp(plain / "policy"), slurp(a / "stages/1-tune/policy"));
  // an interrupted selection (selection.json written, the policy not yet) is done again on --resume
  fs::remove(a / "policy");
  const GearRun again = gear("train --out '" + a.string() + "' --resume");
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_EQ(json::parse(slurp(a / "selection.json")).at("candidates"), cands);
}

TEST_F(TrainStages, ResumeAcrossAndInsideStagesGivesTheUninterruptedRows) {
  const fs::path a = tmp / "a";
  const fs::path cfg = recipe();
  ASSERT_EQ(train(cfg, a).rc, 0);
  const std::vector<std::string> want = deterministic_rows(a / "train_log.csv");
  ASSERT_EQ(want.size(), 4u);

  // stopped at the stage boundary: stage 2 never started
  const fs::path b = tmp / "b";
  fs::copy(a, b, fs::copy_options::recursive);
  fs::remove(b / "policy");
  fs::remove_all(b / "stages/1-tune");
  GearRun rb = gear("train --out '" + b.string() + "' --resume");
  ASSERT_EQ(rb.rc, 0) << rb.err;
  EXPECT_EQ(deterministic_rows(b / "train_log.csv"), want);
  EXPECT_EQ(slurp(b / "policy"), slurp(a / "policy"));

  // stopped inside stage 2, after its checkpoint at iteration 1
  const fs::path c = tmp / "c";
  fs::copy(a, c, fs::copy_options::recursive);
  fs::remove(c / "policy");
  fs::remove(c / "stages/1-tune/policy");
  GearRun rc = gear("train --out '" + c.string() + "' --resume");
  ASSERT_EQ(rc.rc, 0) << rc.err;
  EXPECT_NE(rc.err.find("resumed"), std::string::npos) << rc.err;
  EXPECT_EQ(deterministic_rows(c / "train_log.csv"), want);
  EXPECT_EQ(slurp(c / "policy"), slurp(a / "policy"));

  // stopped inside stage 2 with its checkpoint damaged (no trainer.json): refused, the
  // stage kept, not trained again from its start; a crash between the checkpoint's
  // renames (only checkpoint.old left) resumes from it
  const fs::path d = tmp / "d";
  fs::copy(a, d, fs::copy_options::recursive);
  fs::remove(d / "policy");
  fs::remove(d / "stages/1-tune/policy");
  ASSERT_TRUE(fs::remove(d / "stages/1-tune/checkpoint/trainer.json"));
  const std::string stage_log = slurp(d / "stages/1-tune/train_log.csv");
  GearRun rd = gear("train --out '" + d.string() + "' --resume");
  EXPECT_EQ(rd.rc, 1);
  EXPECT_NE(rd.err.find("1-tune/checkpoint/trainer.json: missing from the checkpoint (incomplete)"), std::string::npos)
      << rd.err;
  EXPECT_EQ(slurp(d / "stages/1-tune/train_log.csv"), stage_log);
  const fs::path e = tmp / "e";
  fs::copy(a, e, fs::copy_options::recursive);
  fs::remove(e / "policy");
  fs::remove(e / "stages/1-tune/policy");
  fs::rename(e / "stages/1-tune/checkpoint", e / "stages/1-tune/checkpoint.old");
  GearRun re = gear("train --out '" + e.string() + "' --resume");
  ASSERT_EQ(re.rc, 0) << re.err;
  EXPECT_NE(re.err.find("resumed"), std::string::npos) << re.err;
  EXPECT_EQ(slurp(e / "policy"), slurp(a / "policy"));

  // a finished run resumes to the same result without training again
  GearRun ra = gear("train --out '" + a.string() + "' --resume");
  ASSERT_EQ(ra.rc, 0) << ra.err;
  EXPECT_EQ(deterministic_rows(a / "train_log.csv"), want);
}

TEST_F(TrainStages, RefusesWhatMakesNoSenseWritingNothing) {
  const fs::path cfg = recipe();
  json bad_stage = json::parse(slurp(cfg))["stages"];
  const GearRun init = train(cfg, tmp / "i", "--init '" + cfg.string() + "'");
  EXPECT_EQ(init.rc, 1);
  EXPECT_NE(init.err.find("gear: error: --init: " + cfg.string()), std::string::npos) << init.err;
  EXPECT_FALSE(fs::exists(tmp / "i"));

  const GearRun steps = train(cfg, tmp / "s", "--steps 100");
  EXPECT_EQ(steps.rc, 1);
  EXPECT_NE(steps.err.find("--steps"), std::string::npos) << steps.err;
  EXPECT_FALSE(fs::exists(tmp / "s"));

  const GearRun empty = train(recipe({{"stages", json::array()}}), tmp / "e");
  EXPECT_EQ(empty.rc, 1);
  EXPECT_NE(empty.err.find("recipe.json: stages: the list is empty"), std::string::npos) << empty.err;
  EXPECT_FALSE(fs::exists(tmp / "e"));

  bad_stage[1]["total_steps"] = 0;
  const GearRun zero = train(recipe({{"stages", bad_stage}}), tmp / "z");
  EXPECT_EQ(zero.rc, 1);
  EXPECT_NE(zero.err.find("stages[1].total_steps"), std::string::npos) << zero.err;
  EXPECT_FALSE(fs::exists(tmp / "z"));

  bad_stage[1]["total_steps"] = 8192;
  bad_stage[1]["ppo"] = {{"bogus", 1}};
  const GearRun unknown = train(recipe({{"stages", bad_stage}}), tmp / "u");
  EXPECT_EQ(unknown.rc, 1);
  EXPECT_NE(unknown.err.find("stages[1].ppo.bogus: unknown key"), std::string::npos) << unknown.err;
  EXPECT_FALSE(fs::exists(tmp / "u"));

  const json select = {{"scenarios", {kSrc + "/scenarios/smoke/hover.json"}}, {"episodes", 16}, {"snapshots", 4},
                       {"stage", "tune"}};
  const auto refused = [&](const json& patch, const std::string& extra, const std::string& want) {
    json s = select;
    s.merge_patch(patch);
    const fs::path out = tmp / "sel";
    const GearRun g = train(recipe({{"select", s}}), out, extra);
    EXPECT_EQ(g.rc, 1) << want;
    EXPECT_NE(g.err.find(want), std::string::npos) << g.err;
    EXPECT_EQ(std::count(g.err.begin(), g.err.end(), '\n'), 1) << g.err;
    EXPECT_FALSE(fs::exists(out)) << want;
  };
  refused({{"stage", "nope"}}, "", "recipe.json: select.stage: must name one of the stages");
  refused({{"bogus", 1}}, "", "recipe.json: select.bogus: unknown key");
  refused({{"episodes", 0}}, "", "recipe.json: select.episodes: must be an integer");
  refused({{"snapshots", 1}}, "", "recipe.json: select.snapshots: must be an integer");
  refused({{"scenarios", {(tmp / "none.json").string()}}}, "", "recipe.json: select.scenarios[0]: ");
  refused(json::object(), "--snapshots 5", "--snapshots 5: ");
  refused({{"scenarios", {kSrc + "/scenarios/smoke/hover.json", kSrc + "/scenarios/smoke/hover.json"}}}, "",
          "recipe.json: select.scenarios[1]: lists");
  refused({{"stage", nullptr}}, "", "recipe.json: select.stage");
  // a whole config file that is refused, naming the file and the key
  const auto refused_file = [&](const std::string& name, const json& cfg, const std::string& want) {
    std::ofstream(tmp / name) << cfg.dump();
    const GearRun g = train(tmp / name, tmp / "f");
    EXPECT_EQ(g.rc, 1) << want;
    EXPECT_NE(g.err.find(name + ": " + want), std::string::npos) << g.err;
    EXPECT_FALSE(fs::exists(tmp / "f")) << want;
  };
  json plain = json::parse(slurp(kSrc + "/policies/configs/hover_smoke.json"));
  plain["select"] = select;
  refused_file("plain.json", plain, "select: chooses among a staged run's snapshots");
  json null_select = json::parse(slurp(recipe()));
  null_select["select"] = nullptr;
  refused_file("null.json", null_select, "select: must be an object");

  const GearRun variant = gear("train --variant nope --config '" + cfg.string() + "' --out '" + (tmp / "v").string() + "'");
  EXPECT_EQ(variant.rc, 1);
  EXPECT_FALSE(fs::exists(tmp / "v"));
}

TEST_F(TrainStages, ResumeWithFewerStepsIsRefusedAndKeepsThePolicy) {
  const fs::path a = tmp / "a";
  const fs::path cfg = kSrc + "/policies/configs/hover_smoke.json";
  ASSERT_EQ(gear("train --variant mlp-multihead-film --config '" + cfg.string() + "' --steps 8192 --threads 1 --out '" +
                 a.string() + "'").rc,
            0);
  const std::string policy = slurp(a / "policy"), log = slurp(a / "train_log.csv");
  const GearRun r = gear("train --out '" + a.string() + "' --resume --steps 4096");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--steps 4096 is below the run's total_steps 8192"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(a / "policy"), policy);
  EXPECT_EQ(slurp(a / "train_log.csv"), log);
  EXPECT_EQ(json::parse(slurp(a / "config.json"))["train_config"]["total_steps"], 8192);
}

// a damaged config.json (a key missing or of another type, an unknown variant, a stage
// folder outside the run) is refused on --resume naming the file and the key, and the run
// folder is left as it was
TEST_F(TrainStages, ResumeRefusesADamagedRecordNamingTheKeyAndWritingNothing) {
  const fs::path plain = tmp / "plain", staged = tmp / "staged";
  ASSERT_EQ(gear("train --variant mlp-multihead-film --config '" + kSrc +
                 "/policies/configs/hover_smoke.json' --steps 4096 --threads 1 --out '" + plain.string() + "'")
                .rc,
            0);
  ASSERT_EQ(train(recipe(), staged).rc, 0);
  const auto refused = [&](const fs::path& run, const json& patch, const std::string& key) {
    const fs::path rec = run / "config.json";
    const std::string good = slurp(rec);
    json bad = json::parse(good);
    bad.merge_patch(patch);
    std::ofstream(rec) << bad.dump(2);
    const std::string before = slurp(rec), log = slurp(run / "train_log.csv");
    const GearRun r = gear("train --resume --out '" + run.string() + "'");
    EXPECT_EQ(r.rc, 1) << patch.dump();
    EXPECT_NE(r.err.find("gear: error: " + rec.string() + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(key), std::string::npos) << key << "\n" << r.err;
    EXPECT_EQ(r.err.find("json.exception"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(rec), before) << patch.dump();
    EXPECT_EQ(slurp(run / "train_log.csv"), log);
    std::ofstream(rec) << good;
  };
  refused(plain, {{"variant", 5}}, "key 'variant' = 5: expected a variant name");
  refused(plain, {{"variant", "zz"}}, "key 'variant': unknown variant 'zz'");
  refused(plain, {{"train_config", nullptr}}, "missing key 'train_config'");
  refused(plain, {{"resumed", "x"}}, "key 'resumed' = \"x\": expected a list");
  refused(staged, {{"stages", "garbage"}}, "key 'stages' = \"garbage\": expected a list of stages");
  refused(staged, {{"resumed", "x"}}, "key 'resumed'");
  refused(staged, {{"threads", "2"}}, "key 'threads' = \"2\": expected an integer");
  json outside = json::parse(slurp(staged / "config.json"))["stages"];
  outside[0]["dir"] = "../elsewhere";
  refused(staged, {{"stages", outside}}, "key 'stages[0].dir' = \"../elsewhere\": expected a folder inside the run");
  json bad_config = json::parse(slurp(staged / "config.json"))["stages"];
  bad_config[1]["train_config"]["ppo"]["epochs"] = 0;
  refused(staged, {{"stages", bad_config}}, "stages[1].ppo.epochs");
}

TEST_F(TrainStages, InterruptedRunsResume) {
  json c = json::parse(slurp(kSrc + "/policies/configs/hover_smoke.json"));
  c["checkpoint_every"] = 2;
  std::ofstream(tmp / "plain.json") << c.dump(2);
  // SIGINT after a second of a long run: the policy as it is, exit 1, what --resume does
  const fs::path a = tmp / "a";
  const GearRun sig = gear_with("timeout --preserve-status -s INT 2 '" + kGear + "'",
                                "train --variant mlp-backbone --config '" + (tmp / "plain.json").string() +
                                    "' --threads 1 --steps 40000000 --out '" + a.string() + "'");
  EXPECT_EQ(sig.rc, 1) << sig.err;
  EXPECT_NE(sig.err.find("SIGINT: training stopped at iteration"), std::string::npos) << sig.err;
  EXPECT_NE(sig.err.find("gear train --resume --out " + a.string() + " continues from"), std::string::npos);
  EXPECT_TRUE(fs::exists(a / "interrupted.policy"));
  // SIGTERM (what a batch system sends) alike
  const fs::path t = tmp / "t";
  const GearRun term = gear_with("timeout --preserve-status -s TERM 2 '" + kGear + "'",
                                 "train --variant mlp-backbone --config '" + (tmp / "plain.json").string() +
                                     "' --threads 1 --steps 40000000 --out '" + t.string() + "'");
  EXPECT_EQ(term.rc, 1) << term.err;
  EXPECT_NE(term.err.find("SIGTERM: training stopped at iteration"), std::string::npos) << term.err;
  EXPECT_TRUE(fs::exists(t / "interrupted.policy"));
  // inside a staged run's stage: the command names the run folder, not the stage's
  const fs::path s = tmp / "s";
  const fs::path long_stage = recipe({{"stages", {{{"name", "base"}, {"total_steps", 40000000}}}}});
  const GearRun staged = gear_with("timeout --preserve-status -s TERM 2 '" + kGear + "'",
                                   "train --variant mlp-backbone --config '" + long_stage.string() +
                                       "' --threads 1 --out '" + s.string() + "'");
  EXPECT_EQ(staged.rc, 1) << staged.err;
  EXPECT_NE(staged.err.find("gear train --resume --out " + s.string() + " continues from"), std::string::npos)
      << staged.err;
  EXPECT_NE(staged.err.find(" of stage 1/1 base"), std::string::npos) << staged.err;
  EXPECT_TRUE(fs::exists(s / "stages/0-base/interrupted.policy"));
  // a corrupt config.json on --resume: refused, naming the file
  std::ofstream(t / "config.json") << "{\"variant\": ";
  const GearRun corrupt = gear("train --resume --out '" + t.string() + "'");
  EXPECT_EQ(corrupt.rc, 1);
  EXPECT_NE(corrupt.err.find((t / "config.json").string()), std::string::npos) << corrupt.err;
  // a run that has config.json but no checkpoint yet starts again on --resume
  const fs::path b = tmp / "b";
  ASSERT_EQ(train(tmp / "plain.json", b, "--steps 16384").rc, 0);  // 4 iterations, checkpoint at 2
  const std::string reference = slurp(b / "policy");
  fs::remove_all(b / "checkpoint");
  fs::remove(b / "policy");
  const GearRun again = gear("train --resume --out '" + b.string() + "'");
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_NE(again.err.find("has no checkpoint yet: starting the run again"), std::string::npos) << again.err;
  EXPECT_EQ(slurp(b / "policy"), reference);  // same seed, same config: the same run
  // a crash between the checkpoint swap's renames leaves only checkpoint.old: resumed from it
  ASSERT_TRUE(fs::exists(b / "checkpoint" / "trainer.json"));
  fs::rename(b / "checkpoint", b / "checkpoint.old");
  const GearRun more = gear("train --resume --steps 24576 --out '" + b.string() + "'");
  ASSERT_EQ(more.rc, 0) << more.err;
  EXPECT_NE(more.err.find("resumed"), std::string::npos) << more.err;
  EXPECT_EQ(more.err.find("no checkpoint"), std::string::npos) << more.err;
  // a checkpoint without its trainer.json (damaged): refused, the run left as it is, not
  // started again from scratch
  const std::string policy = slurp(b / "policy"), log = slurp(b / "train_log.csv");
  ASSERT_TRUE(fs::remove(b / "checkpoint" / "trainer.json"));
  const GearRun damaged = gear("train --resume --steps 32768 --out '" + b.string() + "'");
  EXPECT_EQ(damaged.rc, 1);
  EXPECT_EQ(damaged.err, "gear: error: " + (b / "checkpoint" / "trainer.json").string() +
                             ": missing from the checkpoint (incomplete); restore it, or remove " +
                             (b / "checkpoint").string() + " to train the run again from its start\n");
  EXPECT_TRUE(slurp(b / "policy") == policy);
  EXPECT_TRUE(slurp(b / "train_log.csv") == log);
}


// A resumed plain run takes a snapshot that fell due between the checkpoint's last log row
// and the checkpoint: with log_every 3 and checkpoint_every 4 the snapshot at 3.5 of 7
// iterations comes after row 3 and before the checkpoint at 4, and the run takes it at row 6.
// Resuming from that checkpoint with the snapshots gone is the state a stop during
// iterations 5-6 leaves; the resumed run must take it again, bit for bit.
TEST_F(TrainStages, AResumedRunTakesTheSnapshotDueBeforeItsCheckpoint) {
  json c = json::parse(slurp(kSrc + "/policies/configs/hover_smoke.json"));
  c["checkpoint_every"] = 4;
  c["log_every"] = 3;
  std::ofstream(tmp / "plain.json") << c.dump(2);
  const fs::path a = tmp / "a";
  ASSERT_EQ(train(tmp / "plain.json", a, "--steps 28672 --snapshots 2").rc, 0);  // 7 iterations of 4096 steps
  ASSERT_EQ(json::parse(slurp(a / "checkpoint/trainer.json")).at("iteration"), 4);
  ASSERT_EQ(json::parse(slurp(a / "snapshots/snap1.json")).at("steps"), 6 * 4096);
  const std::string snap1 = slurp(a / "snapshots/snap1.policy"), snap2 = slurp(a / "snapshots/snap2.policy");
  fs::remove_all(a / "snapshots");
  const GearRun r = gear("train --resume --out '" + a.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_TRUE(fs::exists(a / "snapshots/snap1.json")) << "the snapshot due before the checkpoint was not taken";
  EXPECT_EQ(json::parse(slurp(a / "snapshots/snap1.json")).at("steps"), 6 * 4096);
  EXPECT_TRUE(slurp(a / "snapshots/snap1.policy") == snap1);
  EXPECT_TRUE(slurp(a / "snapshots/snap2.policy") == snap2);
}

TEST_F(TrainStages, RefusesAnOutOrAResumeThatWouldMixRuns) {
  const fs::path cfg = kSrc + "/policies/configs/hover_smoke.json";
  const auto one_line_error = [](const GearRun& g, const std::string& want) {
    EXPECT_EQ(g.rc, 1) << want;
    EXPECT_EQ(g.err.rfind("gear: error: ", 0), 0u) << g.err;
    EXPECT_EQ(std::count(g.err.begin(), g.err.end(), '\n'), 1) << g.err;
    EXPECT_NE(g.err.find(want), std::string::npos) << g.err;
  };
  // a folder with someone's files (here an evaluation report) is not a run folder
  fs::create_directories(tmp / "report");
  std::ofstream(tmp / "report" / "results.json") << "{}";
  one_line_error(train(cfg, tmp / "report", "--steps 4096"), "is a non-empty folder that holds no training run");
  EXPECT_EQ(slurp(tmp / "report" / "results.json"), "{}");
  EXPECT_FALSE(fs::exists(tmp / "report" / "config.json"));
  // the working directory (gear runs from the source root here), before anything is read
  one_line_error(gear("train --variant mlp-backbone --config '" + cfg.string() + "' --steps 4096 --out ."),
                 "--out is the working directory or a folder above it");
  EXPECT_FALSE(fs::exists(kSrc + "/train_log.csv"));
  // a parent that is a file: the house message, not the library's
  std::ofstream(tmp / "afile") << "x";
  one_line_error(train(cfg, tmp / "afile" / "run", "--steps 4096"), "afile is not a directory");

  // --config on --resume: only the run's own file, unchanged
  std::ofstream(tmp / "plain.json") << slurp(cfg);
  const fs::path a = tmp / "a";
  ASSERT_EQ(train(tmp / "plain.json", a, "--steps 8192").rc, 0);
  std::ofstream(tmp / "other.json") << slurp(cfg);
  one_line_error(gear("train --resume --config '" + (tmp / "other.json").string() + "' --out '" + a.string() + "'"),
                 "a resumed run keeps its settings");
  EXPECT_EQ(gear("train --resume --steps 12288 --config '" + (tmp / "plain.json").string() + "' --out '" +
                 a.string() + "'").rc, 0);
  json edited = json::parse(slurp(tmp / "plain.json"));
  edited["ppo"]["gamma"] = 0.9;
  std::ofstream(tmp / "plain.json") << edited.dump(2);
  one_line_error(gear("train --resume --config '" + (tmp / "plain.json").string() + "' --out '" + a.string() + "'"),
                 "changed since the run started");
  // without --config: said, and the run goes on with what it recorded
  const GearRun noted = gear("train --resume --steps 16384 --out '" + a.string() + "'");
  EXPECT_EQ(noted.rc, 0) << noted.err;
  EXPECT_NE(noted.err.find("gear: note: " + (tmp / "plain.json").string() + " changed since the run started"),
            std::string::npos) << noted.err;
  EXPECT_EQ(json::parse(slurp(a / "config.json")).at("train_config").at("ppo").at("gamma").at("hover"),
            json::parse(slurp(cfg)).at("ppo").at("gamma"));  // 0.98, not the edit's 0.9

  // a run another process holds: refused, its log untouched
  const std::string log = slurp(a / "train_log.csv");
  const int fd = ::open((a / ".gear-train.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  one_line_error(gear("train --resume --steps 20480 --out '" + a.string() + "'"), "another gear train is writing this run");
  ::close(fd);
  EXPECT_EQ(slurp(a / "train_log.csv"), log);
  fs::copy_file(a / "policy", a / "interrupted.policy");  // as an earlier stop leaves it
  EXPECT_EQ(gear("train --resume --steps 20480 --out '" + a.string() + "'").rc, 0);
  EXPECT_FALSE(fs::exists(a / ".gear-train.lock"));  // released with the call
  EXPECT_FALSE(fs::exists(a / "interrupted.policy"));  // the finished run has gone past it
  const auto seed = json::parse(slurp(a / "config.json")).at("train_config").at("seed").get<std::uint64_t>();
  one_line_error(gear("train --resume --seed " + std::to_string(seed + 1) + " --out '" + a.string() + "'"),
                 "differs from the run's");

  // the start's command line with --resume added (README's form) continues a staged run
  const fs::path staged = recipe(), b = tmp / "b";
  ASSERT_EQ(train(staged, b, "--seed 3").rc, 0);
  const GearRun again = train(staged, b, "--seed 3 --resume");
  EXPECT_EQ(again.rc, 0) << again.err;
  one_line_error(train(staged, b, "--seed 4 --resume"), "--seed 4 differs from the run's 3");

  // more snapshots than the run writes log rows: refused before anything is written
  // (2 iterations of 4096 steps; a snapshot per row at most)
  one_line_error(train(cfg, tmp / "snap", "--steps 8192 --snapshots 3"),
                 "--snapshots 3: the snapshots at k/3 of the run do not fall on 3 different log rows (the run writes 2, one "
                 "per log_every iterations)");
  EXPECT_FALSE(fs::exists(tmp / "snap"));
  EXPECT_EQ(train(cfg, tmp / "snap", "--steps 8192 --snapshots 2").rc, 0);
  EXPECT_TRUE(fs::exists(tmp / "snap" / "snapshots" / "snap2.policy"));
}

}  // namespace
