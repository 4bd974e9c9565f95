// End-to-end tests of cli/cmd_ablate.cpp on a tiny campaign (the hover smoke config split
// into two stages, two variants x two seeds, the smoke hover scenario): `ablate train`
// trains what is missing, publishes each run with its TRAINING.md, resumes an interrupted
// run to the uninterrupted policy and skips finished ones; `ablate eval` writes Table I
// across seeds; after a change of recipe a run of the same training is kept (and ends with
// the new recipe's selection), another one starts again, and `ablate eval` leaves out what
// another recipe made; a run stopped before its first checkpoint starts again; a bad
// campaign or --out is refused with nothing trained or written.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <utility>
#include <vector>

#include "gear_cli.h"

namespace {

using namespace gear_cli_test;
using nlohmann::json;

class Ablate : public GearCli {
 protected:
  fs::path campaign(const json& patch = json::object()) { return tiny_campaign(tmp, patch); }
};

TEST_F(Ablate, TrainsWhatIsMissingResumesAndEvaluatesAcrossSeeds) {
  const fs::path c = campaign();
  // --variant narrows the list; a name the campaign does not hold is refused
  const GearRun only = gear("ablate train --campaign '" + c.string() + "' --variant emlp-multihead-film --dry-run");
  ASSERT_EQ(only.rc, 0) << only.err;
  EXPECT_NE(only.out.find("0 done, 2 to train (2 left out by --variant)"), std::string::npos) << only.out;
  EXPECT_EQ(only.out.find("  mlp-multihead-film"), std::string::npos) << only.out;
  const GearRun other = gear("ablate train --campaign '" + c.string() + "' --variant mlp-film --dry-run");
  EXPECT_EQ(other.rc, 1);
  EXPECT_NE(other.err.find("--variant mlp-film: not a variant of"), std::string::npos) << other.err;
  const GearRun first = gear("ablate train --campaign '" + c.string() + "' --max-runs 1 --snapshots 2");
  ASSERT_EQ(first.rc, 0) << first.err;
  for (const char* f : {"snap1.policy", "snap2.policy"})  // kept in the work folder, not published
    EXPECT_TRUE(fs::exists(tmp / "work/mlp-multihead-film/seed1/snapshots" / f)) << f;
  EXPECT_FALSE(fs::exists(tmp / "policies/mlp-multihead-film/seed1/snapshots"));
  EXPECT_NE(slurp(tmp / "policies/mlp-multihead-film/seed1/TRAINING.md").find("--seed 1 --threads 1 --snapshots 2 --out"),
            std::string::npos);
  EXPECT_NE(first.out.find("4 runs (2 variants x 2 seeds), 0 done, 4 to train"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("3 runs left, ETA"), std::string::npos) << first.out;
  const fs::path p1 = tmp / "policies/mlp-multihead-film/seed1";  // seed-major: first variant, first seed
  for (const char* f : {"policy", "config.json", "train_log.csv", "TRAINING.md"}) EXPECT_TRUE(fs::exists(p1 / f)) << f;
  EXPECT_FALSE(fs::exists(tmp / "policies/emlp-multihead-film/seed1"));
  const std::string md = slurp(p1 / "TRAINING.md");
  EXPECT_NE(md.find("--seed 1"), std::string::npos) << md;
  EXPECT_NE(md.find("16384 env steps"), std::string::npos) << md;
  EXPECT_NE(md.find("- Machine at the start: "), std::string::npos) << md;  // the CPU and build it ran on

  // the next two runs are interrupted inside their second stage (their policy files gone,
  // the checkpoint kept); the campaign resumes them to the policy an uninterrupted run gives
  const auto interrupted = [&](const std::string& variant, int seed) {
    const fs::path w = tmp / "work" / variant / ("seed" + std::to_string(seed));
    const GearRun direct = gear("train --variant " + variant + " --config '" + (tmp / "recipe.json").string() +
                                "' --seed " + std::to_string(seed) + " --threads 1 --out '" + w.string() + "'");
    EXPECT_EQ(direct.rc, 0) << direct.err;
    const std::string policy = slurp(w / "policy");
    fs::remove(w / "policy");
    fs::remove(w / "stages/1-tune/policy");
    return policy;
  };
  const fs::path w = tmp / "work/emlp-multihead-film/seed1";
  const std::string want = interrupted("emlp-multihead-film", 1), want2 = interrupted("mlp-multihead-film", 2);
  // as if the first had started on another machine (config.json's build)
  json rec = json::parse(slurp(w / "config.json"));
  rec["build"]["cpu"] = "Other CPU (family 6 model 1 stepping 1)";
  std::ofstream(w / "config.json") << rec.dump(2);
  const GearRun rest = gear("ablate train --campaign '" + c.string() + "'");
  ASSERT_EQ(rest.rc, 0) << rest.err;
  EXPECT_NE(rest.out.find("1 done, 3 to train"), std::string::npos) << rest.out;
  EXPECT_NE(rest.out.find("resumes " + w.string()), std::string::npos) << rest.out;
  EXPECT_EQ(slurp(tmp / "policies/emlp-multihead-film/seed1/policy"), want);
  EXPECT_EQ(slurp(tmp / "policies/mlp-multihead-film/seed2/policy"), want2);
  // TRAINING.md says whether the resumed parts ran on the start's build and CPU
  const std::string md_other = slurp(tmp / "policies/emlp-multihead-film/seed1/TRAINING.md");
  EXPECT_NE(md_other.find("- Machine at the start: Other CPU (family 6 model 1 stepping 1)"), std::string::npos)
      << md_other;
  EXPECT_NE(md_other.find("part 2: another cpu ("), std::string::npos) << md_other;
  EXPECT_NE(md_other.find("can depart from an uninterrupted run's"), std::string::npos) << md_other;
  const std::string md_same = slurp(tmp / "policies/mlp-multihead-film/seed2/TRAINING.md");
  EXPECT_NE(md_same.find("with the same build on the same CPU, so the resumed rows equal"), std::string::npos)
      << md_same;
  for (const char* v : {"mlp-multihead-film", "emlp-multihead-film"})
    for (const char* s : {"seed1", "seed2"}) EXPECT_TRUE(fs::exists(tmp / "policies" / v / s / "policy")) << v << s;

  const GearRun again = gear("ablate train --campaign '" + c.string() + "'");
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_NE(again.out.find("4 done, 0 to train"), std::string::npos) << again.out;
  // a published policy damaged, or of another variant, is not counted as done: refused,
  // naming the file, before anything is trained
  const fs::path e1 = tmp / "policies/emlp-multihead-film/seed1/policy";
  const std::string good = slurp(e1);
  for (const std::string& bad : {slurp(tmp / "policies/mlp-multihead-film/seed1/policy"), good.substr(0, good.size() / 2)}) {
    std::ofstream(e1, std::ios::binary) << bad;
    const GearRun refused = gear("ablate train --campaign '" + c.string() + "' --dry-run");
    EXPECT_EQ(refused.rc, 1);
    EXPECT_EQ(refused.err.rfind("gear: error: " + c.string() + ": variants: " + e1.string() + ": ", 0), 0u) << refused.err;
    EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
    EXPECT_EQ(refused.out, "");
  }
  std::ofstream(e1, std::ios::binary) << good;

  const fs::path rep = tmp / "report";
  const GearRun ev = gear("ablate eval --campaign '" + c.string() + "' --out '" + rep.string() + "' --no-plots");
  ASSERT_EQ(ev.rc, 0) << ev.err;
  const std::string t1 = slurp(rep / "table1.md");
  EXPECT_NE(t1.find("| **mlp-multihead-film** | 2 |"), std::string::npos) << t1;
  EXPECT_NE(t1.find("| **emlp-multihead-film** | 2 |"), std::string::npos) << t1;
  EXPECT_NE(t1.find("## Findings"), std::string::npos);
  EXPECT_NE(t1.find("| emlp-multihead-film | 2 |"), std::string::npos);  // per-seed row
  const json j = json::parse(slurp(rep / "table1.json"));
  EXPECT_EQ(j["runs"].size(), 4u);
  const json res = json::parse(slurp(rep / "results.json"));
  EXPECT_EQ(res["policies"].size(), 5u);  // geometric + 4
}

// a staged run stopped inside its first stage before any checkpoint (as when a campaign is
// stopped just after starting a run) has nothing to resume: it starts again, and its record
// is the new start's, not a resume of the old build's
TEST_F(Ablate, ARunStoppedBeforeItsFirstCheckpointStartsAgain) {
  const fs::path c = campaign();
  const fs::path w = tmp / "work/mlp-multihead-film/seed1";
  const GearRun direct = gear("train --variant mlp-multihead-film --config '" + (tmp / "recipe.json").string() +
                              "' --seed 1 --threads 1 --out '" + w.string() + "'");
  ASSERT_EQ(direct.rc, 0) << direct.err;
  const std::string want = slurp(w / "policy");
  // what a stop before the first checkpoint leaves: the records and the first stage's log
  fs::remove(w / "policy");
  fs::remove_all(w / "curves");
  std::vector<fs::path> stages;
  for (const auto& e : fs::directory_iterator(w / "stages")) stages.push_back(e.path());
  std::sort(stages.begin(), stages.end());
  ASSERT_EQ(stages.size(), 2u);
  fs::remove_all(stages[1]);
  for (const char* f : {"checkpoint", "policy", "curves"}) fs::remove_all(stages[0] / f);
  json rec = json::parse(slurp(w / "config.json"));
  rec["git_rev"] = "0123456789ab";  // as if another build had begun it
  std::ofstream(w / "config.json") << rec.dump(2);

  const GearRun dry = gear("ablate train --campaign '" + c.string() + "' --dry-run");
  ASSERT_EQ(dry.rc, 0) << dry.err;
  EXPECT_NE(dry.out.find("starts again (" + w.string() + " stopped before its first checkpoint)"), std::string::npos)
      << dry.out;
  const GearRun run = gear("ablate train --campaign '" + c.string() + "' --max-runs 1");
  ASSERT_EQ(run.rc, 0) << run.err;
  EXPECT_NE(run.out.find("run 1/1: mlp-multihead-film seed 1 (from scratch)"), std::string::npos) << run.out;
  const fs::path p = tmp / "policies/mlp-multihead-film/seed1";
  EXPECT_EQ(slurp(p / "policy"), want);
  const json pub = json::parse(slurp(p / "config.json"));
  EXPECT_NE(pub.at("git_rev"), "0123456789ab");
  EXPECT_TRUE(pub.at("resumed").empty()) << pub.at("resumed").dump();
  EXPECT_EQ(slurp(p / "TRAINING.md").find("Resumed"), std::string::npos);
}

TEST_F(Ablate, ARecipeChangeKeepsTheSameTrainingAndRetrainsTheRest) {
  const fs::path c = campaign();
  ASSERT_EQ(gear("ablate train --campaign '" + c.string() + "' --max-runs 2 --snapshots 2").rc, 0);
  const fs::path w1 = tmp / "work/mlp-multihead-film/seed1", w2 = tmp / "work/emlp-multihead-film/seed1";
  const std::string log1 = slurp(w1 / "train_log.csv"), log2 = slurp(w2 / "train_log.csv");
  // the same stages plus a selection: a new recipe file
  json r = json::parse(slurp(tmp / "recipe.json"));
  r["select"] = {{"scenarios", {"scenarios/smoke/hover.json"}}, {"episodes", 8}, {"snapshots", 2}, {"stage", "tune"}};
  std::ofstream(tmp / "recipe.json") << r.dump(2);
  const GearRun dry = gear("ablate train --campaign '" + c.string() + "' --dry-run");
  ASSERT_EQ(dry.rc, 0) << dry.err;
  EXPECT_NE(dry.out.find("0 done, 4 to train (2 of them published with another recipe"), std::string::npos) << dry.out;
  // what the old recipe made is not Table I of the new one
  const GearRun none = gear("ablate eval --campaign '" + c.string() + "' --out '" + (tmp / "r0").string() + "' --no-plots");
  EXPECT_EQ(none.rc, 1);
  EXPECT_NE(none.err.find("2 made with another recipe"), std::string::npos) << none.err;
  EXPECT_FALSE(fs::exists(tmp / "r0"));

  // the first run is kept as it was trained, and ends with the selection
  fs::remove_all(w2 / "snapshots");  // the second cannot choose among snapshots: trained again
  const GearRun re = gear("ablate train --campaign '" + c.string() + "' --max-runs 2 --snapshots 2");
  ASSERT_EQ(re.rc, 0) << re.err;
  EXPECT_EQ(slurp(w1 / "train_log.csv"), log1);  // not retrained: the wall times are the old ones
  EXPECT_TRUE(fs::exists(w1 / "selection.json"));
  const json rec = json::parse(slurp(tmp / "policies/mlp-multihead-film/seed1/config.json"));
  EXPECT_EQ(rec.at("config_sha256").get<std::string>().size(), 64u);
  ASSERT_EQ(rec.at("recipe_changed").size(), 1u);
  EXPECT_TRUE(rec.contains("select"));
  EXPECT_TRUE(fs::exists(tmp / "policies/mlp-multihead-film/seed1/selection.json"));
  EXPECT_NE(re.out.find(w2.string() + " is not a run of"), std::string::npos) << re.out;
  EXPECT_NE(re.out.find("(snapshots missing): starting again"), std::string::npos) << re.out;
  EXPECT_TRUE(fs::exists(w2 / "selection.json"));
  // TRAINING.md names the chosen candidate, its steps and what it was chosen among (here the
  // tune stage is too short for a snapshot: the final policy alone)
  const json sel = json::parse(slurp(w2 / "selection.json"));
  ASSERT_EQ(sel.at("candidates").size(), 1u);
  const std::string md2 = slurp(tmp / "policies/emlp-multihead-film/seed1/TRAINING.md");
  EXPECT_NE(md2.find("`selection.json`): the final policy (" + sel["candidates"][0].at("steps").dump() +
                     " steps), the only candidate, mean success"),
            std::string::npos) << md2;
  EXPECT_FALSE(json::parse(slurp(w2 / "config.json")).contains("recipe_changed"));  // trained again
  EXPECT_EQ(json::parse(slurp(w2 / "config.json")).at("config_sha256"), rec.at("config_sha256"));
  EXPECT_EQ(csv_column(w2 / "train_log.csv", "steps"), csv_column(tmp / "policies/emlp-multihead-film/seed1/train_log.csv", "steps"));

  const GearRun ev = gear("ablate eval --campaign '" + c.string() + "' --out '" + (tmp / "r1").string() + "' --no-plots");
  ASSERT_EQ(ev.rc, 0) << ev.err;
  EXPECT_EQ(json::parse(slurp(tmp / "r1/table1.json"))["runs"].size(), 2u);
}

TEST_F(Ablate, RefusesABadCampaignOrOutWritingNothing) {
  const GearRun unknown = gear("ablate train --campaign '" + campaign({{"variants", {"nope"}}}).string() + "'");
  EXPECT_EQ(unknown.rc, 1);
  EXPECT_NE(unknown.err.find("gear: error: " + (tmp / "campaign.json").string() + ": variants[0]"), std::string::npos)
      << unknown.err;
  EXPECT_FALSE(fs::exists(tmp / "work"));
  EXPECT_FALSE(fs::exists(tmp / "policies"));

  const GearRun recipe = gear("ablate train --campaign '" + campaign({{"recipe", "nope.json"}}).string() + "'");
  EXPECT_EQ(recipe.rc, 1);
  EXPECT_NE(recipe.err.find("recipe: no such file"), std::string::npos) << recipe.err;

  const GearRun dup = gear("ablate train --campaign '" + campaign({{"seeds", {2, 2}}}).string() + "'");
  EXPECT_EQ(dup.rc, 1);
  EXPECT_NE(dup.err.find("seeds[1]"), std::string::npos) << dup.err;

  // folders that would lose or scatter work, and a suite with one scenario twice
  std::ofstream(tmp / "afile") << "x";
  const std::string w = (tmp / "work").string();
  for (const auto& [patch, want] : std::vector<std::pair<json, std::string>>{
           {{{"policies_dir", w}, {"work_dir", w}}, "work_dir: "},
           {{{"work_dir", (tmp / "policies" / "w").string()}}, "overlap"},
           {{{"work_dir", "."}}, "is the working directory or a folder above it"},
           {{{"policies_dir", (tmp / "afile" / "p").string()}}, "afile is not a directory"},
           {{{"suite", {"scenarios/smoke/hover.json", "scenarios/smoke/hover.json"}}}, "suite[1]: "}}) {
    const GearRun r = gear("ablate train --dry-run --campaign '" + campaign(patch).string() + "'");
    EXPECT_EQ(r.rc, 1) << patch.dump();
    EXPECT_NE(r.err.find("gear: error: " + (tmp / "campaign.json").string() + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(want), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(tmp / "work"));
  EXPECT_FALSE(fs::exists(tmp / "policies"));

  const GearRun empty = gear("ablate eval --campaign '" + campaign({{"seeds", json::array()}}).string() +
                             "' --out '" + (tmp / "r").string() + "'");
  EXPECT_EQ(empty.rc, 1);
  EXPECT_NE(empty.err.find("seeds: the list is empty"), std::string::npos) << empty.err;
  EXPECT_FALSE(fs::exists(tmp / "r"));

  // an --out that is not a report directory: refused before any episode
  const fs::path c = campaign();
  ASSERT_EQ(gear("ablate train --campaign '" + c.string() + "' --max-runs 1").rc, 0);
  fs::create_directories(tmp / "notreport");
  std::ofstream(tmp / "notreport/keep.txt") << "mine";
  const GearRun out = gear("ablate eval --campaign '" + c.string() + "' --out '" + (tmp / "notreport").string() + "'");
  EXPECT_EQ(out.rc, 1);
  EXPECT_NE(out.err.find((tmp / "notreport").string()), std::string::npos) << out.err;
  EXPECT_EQ(slurp(tmp / "notreport/keep.txt"), "mine");

  // a published run whose config.json has a key of another type: one error naming the
  // file and the key (not the JSON library's message), for train and eval alike
  fs::path published;
  for (const auto& v : fs::directory_iterator(tmp / "policies"))
    for (const auto& s : fs::directory_iterator(v.path())) published = s.path() / "config.json";
  ASSERT_FALSE(published.empty());
  json rec = json::parse(slurp(published));
  rec["config_sha256"] = 5;
  std::ofstream(published) << rec.dump(2);
  for (const std::string& cmd : {"ablate train --dry-run --campaign '" + c.string() + "'",
                                 "ablate eval --campaign '" + c.string() + "' --out '" + (tmp / "r2").string() + "'"}) {
    const GearRun r = gear(cmd);
    EXPECT_EQ(r.rc, 1) << cmd;
    EXPECT_NE(r.err.find("gear: error: " + published.string() + ": key 'config_sha256' = 5: expected a sha256"),
              std::string::npos)
        << r.err;
  }
  EXPECT_FALSE(fs::exists(tmp / "r2"));
}

}  // namespace
