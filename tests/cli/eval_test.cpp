// End-to-end tests of cli/cmd_eval.cpp: runs build/gear as a person would. Bad input
// (malformed scenario, missing or corrupt policy, foreign --out) gives one error line,
// exit 1 and leaves --out untouched; results.json numbers do not depend on --threads
// (also for networks at odd episode counts);
// several --policy values give one report with a row set per policy; gear check passes
// on the committed baseline and fails on a baseline the run cannot meet.
#include "gear_cli.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace {

using namespace gear_cli_test;
using nlohmann::json;

class Eval : public GearCli {
 protected:
  // a directory holding an earlier result, to prove failures do not touch it
  fs::path earlier_results() {
    const fs::path out = tmp / "out";
    fs::create_directories(out);
    std::ofstream(out / "results.json") << "{\"format\": \"gear-results\", \"earlier\": true}\n";
    return out;
  }

  std::size_t entries(const fs::path& p) {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(p), fs::directory_iterator()));
  }
};

TEST_F(Eval, MalformedScenarioLeavesOutUntouched) {
  const fs::path out = earlier_results();
  json sc = json::parse(slurp(kSrc + "/scenarios/smoke/hover.json"));
  sc["episodez"] = 3;  // unknown key
  const fs::path bad = tmp / "bad_scenario.json";
  std::ofstream(bad) << sc.dump(2);
  const GearRun r = gear("eval --policy geometric --scenario '" + bad.string() + "' --out '" +
                     out.string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("episodez"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
  EXPECT_EQ(slurp(out / "results.json"), "{\"format\": \"gear-results\", \"earlier\": true}\n");
  EXPECT_EQ(entries(out), 1u);
  EXPECT_EQ(entries(tmp), 2u);  // out/ and the bad scenario: nothing staged or left over
}

// deeply nested or huge JSON: one short error line, no crash (eval's scenario, fly's sequence)
TEST_F(Eval, DeepOrHugeJsonGivesAShortErrorNotACrash) {
  const fs::path out = earlier_results();
  const fs::path deep = tmp / "deep.json";
  std::ofstream(deep) << std::string(100000, '[');
  for (const std::string& cmd : {"eval --policy geometric --scenario '" + deep.string() + "' --out '" + out.string() + "'",
                                 "fly --policy geometric --sequence '" + deep.string() + "' --out '" +
                                     (tmp / "fly").string() + "'"}) {
    const GearRun r = gear(cmd);
    EXPECT_EQ(r.rc, 1) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find(deep.string() + ": not accepted: nesting deeper than 64"), std::string::npos) << r.err;
    EXPECT_LT(r.err.size(), 400u);
  }
  // a valid scenario whose "episodes" is a list of 200,000 numbers: the message stays short
  json sc = json::parse(slurp(kSrc + "/scenarios/smoke/hover.json"));
  sc["episodes"] = json::array();
  for (int i = 0; i < 200000; ++i) sc["episodes"].push_back(i);
  const fs::path huge = tmp / "huge.json";
  std::ofstream(huge) << sc.dump();
  const GearRun r = gear("eval --policy geometric --scenario '" + huge.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("episodes"), std::string::npos) << r.err.substr(0, 400);
  EXPECT_LT(r.err.size(), 400u) << r.err.substr(0, 400);
  EXPECT_EQ(slurp(out / "results.json"), "{\"format\": \"gear-results\", \"earlier\": true}\n");
  EXPECT_FALSE(fs::exists(tmp / "fly"));
}

TEST_F(Eval, MissingAndCorruptPolicyLeaveOutUntouched) {
  const fs::path out = tmp / "fresh";
  GearRun r = gear("eval --policy '" + (tmp / "nope.policy").string() +
               "' --scenario scenarios/smoke/hover.json --out '" + out.string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("nope.policy"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  const fs::path corrupt = tmp / "corrupt.policy";
  std::ofstream(corrupt, std::ios::binary) << "not an agent\x01\x02\x03";
  r = gear("eval --policy '" + corrupt.string() + "' --scenario scenarios/smoke/hover.json --out '" +
           out.string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("corrupt.policy"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  const fs::path kept = earlier_results();
  r = gear("eval --policy geometric --scenario scenarios/smoke/nonexistent.json --out '" +
           kept.string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("nonexistent.json"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(kept / "results.json"), "{\"format\": \"gear-results\", \"earlier\": true}\n");
}

// rows are keyed by scenario name: the same scenario twice (or two of one name) is refused
TEST_F(Eval, RefusesTwoScenariosOfOneName) {
  const std::string sc = kSrc + "/scenarios/smoke/hover.json";
  const GearRun r = gear("eval --policy geometric --scenario '" + sc + "' --scenario '" + sc +
                         "' --episodes 2 --out '" + (tmp / "twice").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("gear: error: --scenario " + sc + ": name 'smoke-hover' is also the name of " + sc),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(tmp / "twice"));
}

TEST_F(Eval, RefusesAForeignOutputDirectory) {
  const fs::path mine = tmp / "mine";
  fs::create_directories(mine);
  std::ofstream(mine / "thesis.tex") << "keep";
  const GearRun r = gear("eval --policy geometric --scenario scenarios/smoke/hover.json --episodes 2 "
                     "--out '" + mine.string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("results.json"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(mine / "thesis.tex"), "keep");
  EXPECT_EQ(entries(mine), 1u);
  // a results.json that is not a gear report does not make the folder ours to replace
  for (const std::string& text : {std::string("{\"not\": \"gear\"}"), std::string("not json"),
                                  std::string("{\"format\": \"gear-fly-outcome\"}")}) {
    std::ofstream(mine / "results.json") << text;
    const GearRun again = gear("eval --policy geometric --scenario scenarios/smoke/hover.json --episodes 2 "
                               "--out '" + mine.string() + "'");
    EXPECT_EQ(again.rc, 1) << text;
    EXPECT_NE(again.err.find("results.json that does not say \"format\": \"gear-results\""), std::string::npos)
        << again.err;
    EXPECT_EQ(slurp(mine / "thesis.tex"), "keep");
    EXPECT_EQ(slurp(mine / "results.json"), text);
  }
  // an earlier report that holds an input of the new command: replacing it would delete it
  const fs::path rep = tmp / "rep";
  ASSERT_EQ(gear("eval --policy geometric --scenario scenarios/smoke/hover.json --episodes 2 --no-plots --out '" +
                 rep.string() + "'").rc, 0);
  std::ofstream(rep / "my_hover.json") << slurp(kSrc + "/scenarios/smoke/hover.json");
  const GearRun inside = gear("eval --policy geometric --scenario '" + (rep / "my_hover.json").string() +
                              "' --episodes 2 --no-plots --out '" + rep.string() + "'");
  EXPECT_EQ(inside.rc, 1);
  EXPECT_NE(inside.err.find("--out holds the input"), std::string::npos) << inside.err;
  EXPECT_TRUE(fs::exists(rep / "my_hover.json"));
}

// refused before the first episode: --out . (the working directory), --out under a file,
// a missing --paper-table (a full-suite run would otherwise fail only after the episodes)
TEST_F(Eval, RefusesBadOutputsAndTablesBeforeRunning) {
  const std::string run = "eval --policy geometric --scenario scenarios/paper/hover.json ";
  const GearRun dot = gear(run + "--out .");
  EXPECT_EQ(dot.rc, 1);
  EXPECT_NE(dot.err.find("working directory"), std::string::npos) << dot.err;
  std::ofstream(tmp / "afile") << "x";
  const GearRun under = gear(run + "--out '" + (tmp / "afile" / "sub").string() + "'");
  EXPECT_EQ(under.rc, 1);
  EXPECT_NE(under.err.find("is not a directory"), std::string::npos) << under.err;
  const GearRun table = gear(run + "--paper-table '" + (tmp / "nope.json").string() + "' --out '" +
                             (tmp / "o").string() + "'");
  EXPECT_EQ(table.rc, 1);
  EXPECT_NE(table.err.find("nope.json"), std::string::npos) << table.err;
  EXPECT_FALSE(fs::exists(tmp / "o"));
  // a corrupt one likewise
  std::ofstream(tmp / "corrupt.json") << "{\"rows\": [";
  const GearRun bad_table = gear(run + "--paper-table '" + (tmp / "corrupt.json").string() + "' --out '" +
                                 (tmp / "o").string() + "'");
  EXPECT_EQ(bad_table.rc, 1);
  EXPECT_NE(bad_table.err.find("corrupt.json"), std::string::npos) << bad_table.err;
  EXPECT_FALSE(fs::exists(tmp / "o"));
  // a place where no folder can be made (the staging folder would fail after the run)
  const GearRun proc = gear(run + "--out /proc/gear-eval-test");
  EXPECT_EQ(proc.rc, 1);
  EXPECT_NE(proc.err.find("cannot create folders in /proc"), std::string::npos) << proc.err;
  // none of them ran the 4096 episodes
  for (const GearRun* r : {&dot, &under, &table, &bad_table, &proc})
    EXPECT_EQ(r->out.find("env steps"), std::string::npos) << r->out;
}

// networks, an episode count that splits unevenly, thread counts that cut the batch at odd
// columns: every metric is the same to the last digit (harness/runner.cpp, whole panels)
TEST_F(Eval, NetworkMetricsDoNotDependOnThreadsAtOddEpisodeCounts) {
  const std::string common =
      "eval --policy policies/emlp-multihead-film/policy --policy policies/mlp-multihead-film/policy "
      "--scenario scenarios/smoke/hover.json scenarios/smoke/flip.json --episodes 97 --no-plots ";
  json first;
  for (const char* t : {"1", "2", "3", "7"}) {
    const fs::path out = tmp / (std::string("t") + t);
    const GearRun r = gear(common + "--threads " + t + " --out '" + out.string() + "'");
    ASSERT_EQ(r.rc, 0) << r.err;
    const json j = json::parse(slurp(out / "results.json"));
    if (first.is_null()) first = j["results"];
    EXPECT_EQ(j["results"], first) << "--threads " << t;
  }
}

// episodes.csv: one row per episode, its success column sums to results' successes, the
// conditions are the ones drawn; SR-vs-factor plots for the factor that varies
TEST_F(Eval, EpisodesCsvAndFactorPlots) {
  const fs::path out = tmp / "out";
  const GearRun r = gear("eval --policy geometric --policy policies/emlp-multihead-film/policy "
                         "--scenario scenarios/robustness/hover_mass_sweep.json "
                         "scenarios/robustness/hover_action_latency.json --episodes 40 --threads 2 --out '" +
                         out.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(slurp(out / "results.json"));
  long long successes = 0, episodes = 0;
  for (const auto& row : j["results"])
    if (row["split"] == "all") successes += row["successes"].get<long long>(), episodes += row["episodes"].get<long long>();
  const auto success = csv_column(out / "episodes.csv", "success");
  EXPECT_EQ(static_cast<long long>(success.size()), episodes);
  EXPECT_EQ(episodes, 2 * 2 * 40);
  double sum = 0;
  for (double x : success) sum += x;
  EXPECT_EQ(static_cast<long long>(sum), successes);
  const auto mass = csv_column(out / "episodes.csv", "mass");
  const auto delay = csv_column(out / "episodes.csv", "action_delay_ms");
  double lo = 1e9, hi = -1e9;
  for (size_t i = 0; i < mass.size() / 2; ++i) lo = std::min(lo, mass[i]), hi = std::max(hi, mass[i]);
  EXPECT_GE(lo, 0.7 - 1e-9);
  EXPECT_LE(hi, 1.5 + 1e-9);
  EXPECT_GT(hi - lo, 0.4);  // it varies
  for (double d : delay) EXPECT_EQ(d, std::round(d));
  EXPECT_TRUE(fs::exists(out / "plots" / "sr_vs_mass_robust-hover_mass_sweep.png"));
  EXPECT_TRUE(fs::exists(out / "plots" / "sr_vs_action_delay_robust-hover_action_latency.png"));
  EXPECT_FALSE(fs::exists(out / "plots" / "sr_vs_wind_robust-hover_mass_sweep.png"));
  // the usual ±10 % randomisation alone draws no factor figure
  EXPECT_FALSE(fs::exists(out / "plots" / "sr_vs_mass_robust-hover_action_latency.png"));
}

// wind, gusts and delays keep results independent of the thread count
TEST_F(Eval, WindAndLatencyDoNotDependOnThreads) {
  const fs::path sc = tmp / "windy.json";
  json s = json::parse(slurp(kSrc + "/scenarios/robustness/hover_combined.json"));
  s["latency"]["observation_ms"] = json::array({0, 15});
  std::ofstream(sc) << s.dump();
  json first;
  for (const char* t : {"1", "3"}) {
    const fs::path out = tmp / (std::string("t") + t);
    const GearRun r = gear("eval --policy geometric --policy policies/emlp-multihead-film/policy --scenario '" +
                           sc.string() + "' --episodes 37 --no-plots --threads " + t + " --out '" + out.string() + "'");
    ASSERT_EQ(r.rc, 0) << r.err;
    const json j = json::parse(slurp(out / "results.json"));
    if (first.is_null()) first = j["results"];
    EXPECT_EQ(j["results"], first) << "--threads " << t;
  }
}

// bad robustness keys: one error line naming the file and key, --out untouched
TEST_F(Eval, BadRobustnessKeysLeaveOutUntouched) {
  const fs::path out = tmp / "out";
  fs::create_directories(out);
  std::ofstream(out / "results.json") << "{\"format\": \"gear-results\"}";
  const json base = json::parse(slurp(kSrc + "/scenarios/robustness/hover_combined.json"));
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"physics", {{"scale", {{"mass", -1}}}}}}, "physics.scale.mass"},
      {{{"physics", {{"scale", {{"motor_f_max", 0.3}}}}}}, "thrust-to-weight"},
      // written as 1e400 below: the JSON parser refuses it, quoting the number
      {{{"wind", {{"speed_m_s", 12345.5}}}}, "1e400"},
      {{{"wind", {{"speed_m_s", 30.5}}}}, "wind.speed_m_s"},
      {{{"latency", {{"action_ms", 0.5}}}}, "latency.action_ms"},
      {{{"latency", {{"observation_ms", -10}}}}, "latency.observation_ms"},
      {{{"wind", {{"gusts", {{"model", "dryden"}, {"intensity_m_s", 1}, {"length_scale_m", 20}, {"x", 1}}}}}},
       "wind.gusts.x"},
  };
  for (const auto& [patch, key] : cases) {
    json s = base;
    s.merge_patch(patch);
    const fs::path f = tmp / "bad.json";
    std::string text = s.dump();
    if (const auto at = text.find("12345.5"); at != std::string::npos) text.replace(at, 7, "1e400");
    std::ofstream(f) << text;
    const GearRun r = gear("eval --policy geometric --scenario '" + f.string() + "' --out '" + out.string() + "'");
    EXPECT_EQ(r.rc, 1) << key;
    EXPECT_NE(r.err.find("gear: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(key), std::string::npos) << key << ": " << r.err;
    EXPECT_EQ(slurp(out / "results.json"), "{\"format\": \"gear-results\"}");
  }
}

// re-running an evaluation changes only its run section (time, throughput, the command
// line): results, CSVs, the summary above "## Run" and every plot are byte for byte equal
TEST_F(Eval, ReRunChangesOnlyTheRunSection) {
  const std::string run = "eval --policy geometric --policy policies/mlp-film/seed1/policy --scenario "
                          "scenarios/smoke/hover.json scenarios/smoke/flip.json --threads 2 --out ";
  for (const char* d : {"a", "b"}) ASSERT_EQ(gear(run + "'" + (tmp / d).string() + "'").rc, 0);
  auto without_run = [](json j) {
    for (const char* k : {"command_line", "env_steps_per_s", "wall_s", "started_utc"}) j.erase(k);
    for (auto& p : j["policies"]) p.erase("env_steps_per_s"), p.erase("wall_s");
    return j;
  };
  EXPECT_EQ(without_run(json::parse(slurp(tmp / "a" / "results.json"))),
            without_run(json::parse(slurp(tmp / "b" / "results.json"))));
  for (const char* f : {"results.csv", "episodes.csv"}) EXPECT_EQ(slurp(tmp / "a" / f), slurp(tmp / "b" / f)) << f;
  const std::string ma = slurp(tmp / "a" / "summary.md"), mb = slurp(tmp / "b" / "summary.md");
  EXPECT_EQ(ma.substr(0, ma.find("## Run")), mb.substr(0, mb.find("## Run")));
  int plots = 0;
  for (const auto& e : fs::directory_iterator(tmp / "a" / "plots")) {
    EXPECT_EQ(slurp(e.path()), slurp(tmp / "b" / "plots" / e.path().filename())) << e.path();
    ++plots;
  }
  EXPECT_GT(plots, 3);
  // and no absolute path of this machine in the report, except the --out it was given
  std::string a = slurp(tmp / "a" / "results.json") + ma;
  for (std::size_t at; (at = a.find(tmp.string())) != std::string::npos;) a.erase(at, tmp.string().size());
  EXPECT_EQ(a.find(kSrc), std::string::npos);
  EXPECT_EQ(a.find("\"/"), std::string::npos);
}

TEST_F(Eval, SameNumbersForOneAndTwoThreads) {
  const std::string common =
      "eval --policy geometric --scenario scenarios/smoke/hover.json scenarios/smoke/flip.json "
      "scenarios/smoke/roll.json scenarios/smoke/rotate.json --episodes 24 --no-plots ";
  const GearRun r1 = gear(common + "--threads 1 --out '" + (tmp / "t1").string() + "'");
  ASSERT_EQ(r1.rc, 0) << r1.err;
  const GearRun r2 = gear(common + "--threads 2 --out '" + (tmp / "t2").string() + "'");
  ASSERT_EQ(r2.rc, 0) << r2.err;
  const json j1 = json::parse(slurp(tmp / "t1" / "results.json"));
  const json j2 = json::parse(slurp(tmp / "t2" / "results.json"));
  EXPECT_EQ(j1["threads"], 1);
  EXPECT_EQ(j2["threads"], 2);
  EXPECT_EQ(j1["results"], j2["results"]);
  EXPECT_EQ(j1["scenarios"], j2["scenarios"]);
  EXPECT_EQ(j1["env_steps"], j2["env_steps"]);
  // the required keys, and the run summary's throughput line
  EXPECT_EQ(j1["policy"], "geometric");
  EXPECT_TRUE(j1["policy_sha256"].is_null());
  EXPECT_EQ(j1["scenarios"].size(), 4u);
  EXPECT_EQ(j1["scenarios"][0]["sha256"].get<std::string>().size(), 64u);
  EXPECT_GE(j1["results"].size(), 4u * 2);  // at least id (or ood) + all per task
  for (const auto& row : j1["results"])
    for (const char* key : {"task", "split", "episodes", "success_rate", "success_ci", "scd",
                            "error_mean", "error_name"})
      EXPECT_TRUE(row.contains(key)) << key;
  // the flip scenario holds commands inside and outside its training range: id + ood = all
  int id = -1, ood = -1, all = -1;
  for (const auto& row : j1["results"])
    if (row["task"] == "flip")
      (row["split"] == "id" ? id : row["split"] == "ood" ? ood : all) = row["episodes"];
  EXPECT_GT(id, 0);
  EXPECT_GT(ood, 0);
  EXPECT_EQ(id + ood, all);
  EXPECT_EQ(all, 24);
  EXPECT_NE(r1.out.find("env-steps/s"), std::string::npos) << r1.out;
  EXPECT_TRUE(fs::exists(tmp / "t1" / "summary.md"));
  EXPECT_TRUE(fs::exists(tmp / "t1" / "results.csv"));
  EXPECT_FALSE(fs::exists(tmp / "t1" / "plots"));
}

TEST_F(Eval, SeveralPoliciesOneReport) {
  const GearRun r = gear("eval --policy geometric --policy geometric --scenario "
                     "scenarios/smoke/hover.json --episodes 4 --seed 5 --record 2 --out '" +
                     (tmp / "multi").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(slurp(tmp / "multi" / "results.json"));
  EXPECT_TRUE(j["policy"].is_null());
  ASSERT_EQ(j["policies"].size(), 2u);
  EXPECT_EQ(j["policies"][1]["label"], "classical control #2");
  EXPECT_EQ(j["seed"], 5);
  EXPECT_EQ(j["scenarios"][0]["seed"], 5);
  EXPECT_EQ(j["scenarios"][0]["episodes"], 4);
  // identical policies, identical seeds: identical numbers in both row sets
  std::vector<json> a, b;
  for (const auto& row : j["results"]) (row["label"] == "classical control" ? a : b).push_back(row);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i]["success_rate"], b[i]["success_rate"]);
    EXPECT_EQ(a[i]["error_mean"], b[i]["error_mean"]);
  }
  const std::string md = slurp(tmp / "multi" / "summary.md");
  EXPECT_NE(md.find("| classical control | **ours** |"), std::string::npos);
  EXPECT_NE(md.find("| classical control #2 | **ours** |"), std::string::npos);
  EXPECT_TRUE(fs::exists(tmp / "multi" / "plots" / "trajectories_classical-control_smoke-hover.png"));
}

TEST_F(Eval, LabelsNameTheRowsOfPoliciesOfOneVariant) {
  const GearRun r = gear("eval --policy geometric --policy geometric --label 'run A' --label 'run B' --scenario "
                         "scenarios/smoke/hover.json --episodes 2 --no-plots --out '" + (tmp / "l").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(slurp(tmp / "l" / "results.json"));
  EXPECT_EQ(j["policies"][0]["label"], "run A");
  EXPECT_EQ(j["policies"][1]["label"], "run B");
  const GearRun bad = gear("eval --policy geometric --policy geometric --label 'only one' --scenario "
                           "scenarios/smoke/hover.json --episodes 2 --out '" + (tmp / "m").string() + "'");
  EXPECT_EQ(bad.rc, 1);
  EXPECT_NE(bad.err.find("--label: give one per --policy"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(tmp / "m"));
  // a label is a Markdown cell: no '|', no control characters, not empty
  for (const std::string& label : {std::string("'a|b'"), std::string("''"), std::string("'a\nb'")}) {
    const GearRun cell = gear("eval --policy geometric --label " + label +
                              " --scenario scenarios/smoke/hover.json --episodes 2 --out '" + (tmp / "m").string() + "'");
    EXPECT_EQ(cell.rc, 2) << label;
    EXPECT_NE(cell.err.find("--label"), std::string::npos) << cell.err;
    EXPECT_FALSE(fs::exists(tmp / "m"));
  }
  // an empty --out is refused before the first episode
  const GearRun empty_out = gear("eval --policy geometric --scenario scenarios/smoke/hover.json --out ''");
  EXPECT_EQ(empty_out.rc, 2);
  EXPECT_NE(empty_out.err.find("--out"), std::string::npos) << empty_out.err;
  EXPECT_EQ(empty_out.out.find("env-steps/s"), std::string::npos) << empty_out.out;
}

// gear check evaluates every shipped policy: policies/<variant>/seed<S>/policy and those
// of a campaign whose policies_dir is a folder of policies/ (policies/<dir>/<variant>/seed<S>);
// one the baseline does not list yet is evaluated and named, not checked
TEST_F(Eval, CheckFindsEveryShippedPolicyIncludingACampaignFolder) {
  const fs::path root = tmp / "tree";
  for (const char* dir : {"policies/mlp-film/seed9", "policies/next/mlp-multihead-film/seed4",
                          "policies/mlp-film/base/seed1", "policies/configs"})
    fs::create_directories(root / dir);
  for (const char* dir :
       {"policies/mlp-film/seed9", "policies/next/mlp-multihead-film/seed4", "policies/mlp-film/base/seed1"})
    fs::copy_file(kSrc + "/policies/mlp-multihead-film/seed1/policy", root / dir / "policy");
  json sc = json::parse(slurp(kSrc + "/scenarios/smoke/hover.json"));
  sc["episodes"] = 4;
  std::ofstream(root / "hover.json") << sc.dump(2);
  const json b = {{"format", "gear-baseline"},
                  {"version", 1},
                  {"scenarios", {(root / "hover.json").string()}},
                  {"policies", {"geometric"}},
                  {"entries",
                   {{{"policy", "geometric"}, {"task", "hover"}, {"split", "all"}, {"episodes", 4}, {"successes", 0}}}}};
  std::ofstream(root / "baseline.json") << b.dump(2);
  const GearRun r = gear_with("cd '" + root.string() + "' && '" + kGear + "'",
                              "check --baseline baseline.json --no-plots --out out");
  EXPECT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("policies/mlp-film/seed9/policy: no baseline yet"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("policies/next/mlp-multihead-film/seed4/policy: no baseline yet"), std::string::npos) << r.out;
  // a variant folder's other sub-folders are not campaign folders
  EXPECT_EQ(r.out.find("policies/mlp-film/base/seed1/policy"), std::string::npos) << r.out;
}

TEST_F(Eval, CheckPassesOnTheCommittedBaselineAndFailsBelowIt) {
  const std::string baseline = kSrc + "/reports/ci_baseline.json";
  GearRun r = gear("check --baseline '" + baseline + "' --no-plots --out '" + (tmp / "ok").string() + "'");
  EXPECT_EQ(r.rc, 0) << r.out << r.err;
  const json check = json::parse(slurp(tmp / "ok" / "check.json"));
  EXPECT_EQ(check["pass"], true);

  // a hover scenario no controller can pass (1 µm tolerance) against a baseline that
  // records a perfect score must fail the check
  json sc = json::parse(slurp(kSrc + "/scenarios/smoke/hover.json"));
  sc["task_params"]["hover_pos_tol_m"] = 1e-6;
  const fs::path hard = tmp / "hard_hover.json";
  std::ofstream(hard) << sc.dump(2);
  const json b = {{"format", "gear-baseline"},
                  {"version", 1},
                  {"scenarios", {hard.string()}},
                  {"policies", {"geometric"}},
                  {"entries",
                   {{{"policy", "geometric"}, {"task", "hover"}, {"split", "all"},
                     {"episodes", 64}, {"successes", 64}}}}};
  const fs::path strict = tmp / "strict_baseline.json";
  std::ofstream(strict) << b.dump(2);
  r = gear("check --baseline '" + strict.string() + "' --no-plots --out '" + (tmp / "bad").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.out.find("REGRESSION"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("regression check failed"), std::string::npos) << r.err;
  EXPECT_EQ(json::parse(slurp(tmp / "bad" / "check.json"))["pass"], false);

  // the committed baseline's entries for a policy whose file is not the one it was made
  // from fail as "a different policy file" (a swapped policy is not a regression)
  json committed = json::parse(slurp(baseline));
  ASSERT_TRUE(committed.contains("sha256")) << "gear check --update records every policy file's sha256";
  const std::string first = committed["sha256"].begin().key();
  committed["sha256"][first] = std::string(64, '0');
  const fs::path swapped = tmp / "swapped_baseline.json";
  std::ofstream(swapped) << committed.dump(2);
  r = gear("check --baseline '" + swapped.string() + "' --no-plots --out '" + (tmp / "swap").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.out.find(first + ": a different policy file than the baseline's"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("entries of a policy file other than the baseline's (sha256)"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("below their Wilson floor"), std::string::npos) << r.err;

  // a policy file that disappeared fails as missing, named, not as a low success rate
  const std::string gone = (tmp / "gone" / "policy").string();
  const json m = {{"format", "gear-baseline"},
                  {"version", 1},
                  {"scenarios", {kSrc + "/scenarios/smoke/hover.json"}},
                  {"policies", {"geometric", gone}},
                  {"entries",
                   {{{"policy", "geometric"}, {"task", "hover"}, {"split", "all"}, {"episodes", 64}, {"successes", 0}},
                    {{"policy", gone}, {"task", "hover"}, {"split", "all"}, {"episodes", 64}, {"successes", 60}}}}};
  const fs::path missing = tmp / "missing_baseline.json";
  std::ofstream(missing) << m.dump(2);
  r = gear("check --baseline '" + missing.string() + "' --no-plots --out '" + (tmp / "gone_out").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.out.find(gone + ": policy file missing"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("1 entries of 1 missing policy file(s): " + gone), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Wilson floor"), std::string::npos) << r.err;  // geometric passes

  // a scenario the baseline names that does not load: the baseline file and key are named
  json z = m;
  z["scenarios"] = {(tmp / "zzz.json").string()};
  const fs::path bad_scenario = tmp / "bad_scenario_baseline.json";
  std::ofstream(bad_scenario) << z.dump(2);
  r = gear("check --baseline '" + bad_scenario.string() + "' --no-plots --out '" + (tmp / "z_out").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("gear: error: " + bad_scenario.string() + ": scenarios[0]: " + (tmp / "zzz.json").string()),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(tmp / "z_out"));

  // a policy file the baseline lists that does not load (truncated): named as the baseline's
  fs::create_directories(tmp / "gone");
  std::ofstream(gone, std::ios::binary) << slurp(kSrc + "/policies/emlp-film/seed1/policy").substr(0, 1000);
  r = gear("check --baseline '" + missing.string() + "' --no-plots --out '" + (tmp / "t_out").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(r.err.rfind("gear: error: " + missing.string() + ": policies[1]: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("checksum"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "t_out"));
}

}  // namespace
