// Tests of cli/cmd_quality.cpp: gear quality evaluates every snapshot of a run in k order
// into time_to_quality.csv (+ .png); a snapshot record with a missing, mistyped or negative
// field, a k listed twice, or a snapshot of another variant is refused naming the file and
// field before any episode, and a previous report in --out is kept; --from-csv plots the
// rows of an earlier report beside new runs without evaluating them, and refuses a
// malformed one naming the file, line and column.
#include <nlohmann/json.hpp>
#include <tuple>
#include <vector>

#include "gear_cli.h"

namespace gear_cli_test {
namespace {

using nlohmann::json;

class Quality : public GearCli {
 protected:
  GearRun quality(const fs::path& run, const fs::path& out) {
    return gear("quality --run '" + run.string() + "' --scenario scenarios/smoke/hover.json --episodes 8 --threads 2 "
                "--out '" + out.string() + "'");
  }
};

// a run folder with snapshots copied from committed policies: (k, policy file, record)
fs::path fake_run(const fs::path& dir, const std::vector<std::tuple<int, std::string, json>>& snaps) {
  fs::create_directories(dir / "snapshots");
  for (const auto& [k, policy, rec] : snaps) {
    fs::copy_file(kSrc + "/" + policy, dir / "snapshots" / ("snap" + std::to_string(k) + ".policy"));
    std::ofstream(dir / "snapshots" / ("snap" + std::to_string(k) + ".json")) << rec.dump();
  }
  return dir;
}

const std::string kFilm1 = "policies/mlp-film/seed1/policy", kFilm2 = "policies/mlp-film/seed2/policy";

TEST_F(Quality, EvaluatesEverySnapshotInOrder) {
  const fs::path run = fake_run(tmp / "run", {{2, kFilm2, {{"k", 2}, {"steps", 2000}, {"wall_s", 20.0}}},
                                              {1, kFilm1, {{"k", 1}, {"steps", 1000}, {"wall_s", 10.0}}}});
  const GearRun r = quality(run, tmp / "q");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(csv_column(tmp / "q/time_to_quality.csv", "k"), (std::vector<double>{1, 2}));
  EXPECT_EQ(csv_column(tmp / "q/time_to_quality.csv", "steps"), (std::vector<double>{1000, 2000}));
  for (double m : csv_column(tmp / "q/time_to_quality.csv", "mean_success")) {
    EXPECT_GE(m, 0.0);
    EXPECT_LE(m, 1.0);
  }
  EXPECT_TRUE(fs::exists(tmp / "q/time_to_quality.png"));
}

TEST_F(Quality, RefusesBadSnapshotsBeforeAnyEpisode) {
  const json ok1 = {{"k", 1}, {"steps", 1000}, {"wall_s", 10.0}};
  const fs::path out = tmp / "q";
  fs::create_directories(out);
  std::ofstream(out / "time_to_quality.csv") << "earlier report\n";
  const std::vector<std::pair<json, std::string>> bad_records = {
      {{{"k", 2}, {"steps", "2000"}, {"wall_s", 1.0}}, "field 'steps' must be a number"},
      {{{"k", 2}, {"steps", -5}, {"wall_s", 1.0}}, "field 'steps' must be a finite number >= 0"},
      {{{"k", 2}, {"wall_s", 1.0}}, "field 'steps' missing"},
      {{{"k", 1}, {"steps", 2000}, {"wall_s", 1.0}}, "field 'k': snapshot 1 is listed twice"}};
  int i = 0;
  for (const auto& [rec, want] : bad_records) {
    const fs::path run = tmp / ("run" + std::to_string(i++));
    fake_run(run, {{1, kFilm1, ok1}});
    fs::copy_file(kSrc + "/" + kFilm2, run / "snapshots/snap2.policy");
    std::ofstream(run / "snapshots/snap2.json") << rec.dump();
    const GearRun r = quality(run, out);
    EXPECT_EQ(r.rc, 1) << want;
    EXPECT_NE(r.err.find("snap2.json: " + want), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("quality:"), std::string::npos) << "evaluated before refusing: " << r.out;
  }
  const fs::path mixed = fake_run(tmp / "mixed", {{1, kFilm1, ok1},
                                                  {2, "policies/mlp-backbone/seed1/policy",
                                                   {{"k", 2}, {"steps", 2000}, {"wall_s", 20.0}}}});
  const GearRun m = quality(mixed, out);
  EXPECT_EQ(m.rc, 1);
  EXPECT_NE(m.err.find("holds variant mlp-backbone, the run's other snapshots mlp-film"), std::string::npos) << m.err;
  // a snapshot without its record is not dropped silently
  const fs::path lone = fake_run(tmp / "lone", {{1, kFilm1, ok1}});
  fs::copy_file(kSrc + "/" + kFilm2, lone / "snapshots/snap2.policy");
  const GearRun l = quality(lone, out);
  EXPECT_EQ(l.rc, 1);
  EXPECT_NE(l.err.find("snap2.policy: its record snap2.json (steps, wall seconds) is missing"), std::string::npos) << l.err;
  // one run twice, or --scenario without --run (it would be ignored)
  const GearRun twice = gear("quality --run '" + lone.string() + "' --run '" + lone.string() +
                             "/' --scenario scenarios/smoke/hover.json --out '" + out.string() + "'");
  EXPECT_EQ(twice.rc, 1);
  EXPECT_NE(twice.err.find(": given twice"), std::string::npos) << twice.err;
  std::ofstream(tmp / "earlier.csv") << "x\n";
  const GearRun ignored = gear("quality --from-csv '" + (tmp / "earlier.csv").string() +
                               "' --scenario scenarios/smoke/hover.json --out '" + out.string() + "'");
  EXPECT_EQ(ignored.rc, 1);
  EXPECT_NE(ignored.err.find("--scenario evaluates --run snapshots: without --run it would be ignored"),
            std::string::npos) << ignored.err;
  EXPECT_EQ(slurp(out / "time_to_quality.csv"), "earlier report\n");
}

TEST_F(Quality, EarlierRowsArePlottedBesideTheRunsWithoutEvaluation) {
  const fs::path run = fake_run(tmp / "run", {{1, kFilm1, {{"k", 1}, {"steps", 1000}, {"wall_s", 10.0}}},
                                              {2, kFilm2, {{"k", 2}, {"steps", 2000}, {"wall_s", 20.0}}}});
  ASSERT_EQ(quality(run, tmp / "q").rc, 0);
  const std::string earlier = slurp(tmp / "q/time_to_quality.csv");

  // only earlier rows: nothing evaluated, the same table, a figure
  const GearRun only = gear("quality --from-csv '" + (tmp / "q/time_to_quality.csv").string() + "' --out '" +
                            (tmp / "q2").string() + "'");
  ASSERT_EQ(only.rc, 0) << only.err;
  EXPECT_EQ(only.out.find("quality:"), std::string::npos) << only.out;
  EXPECT_EQ(slurp(tmp / "q2/time_to_quality.csv"), earlier);
  EXPECT_TRUE(fs::exists(tmp / "q2/time_to_quality.png"));

  // beside a run: the earlier rows first, then the run's, evaluated now
  const GearRun both = gear("quality --run '" + run.string() + "' --label again --from-csv '" +
                            (tmp / "q/time_to_quality.csv").string() +
                            "' --scenario scenarios/smoke/hover.json --episodes 8 --threads 2 --out '" +
                            (tmp / "q3").string() + "'");
  ASSERT_EQ(both.rc, 0) << both.err;
  EXPECT_EQ(csv_column(tmp / "q3/time_to_quality.csv", "k"), (std::vector<double>{1, 2, 1, 2}));
  const std::vector<double> first = csv_column(tmp / "q/time_to_quality.csv", "mean_success");
  std::vector<double> twice = first;  // the same snapshots, evaluated again with the same seeds
  twice.insert(twice.end(), first.begin(), first.end());
  EXPECT_EQ(csv_column(tmp / "q3/time_to_quality.csv", "mean_success"), twice);

  // bad input: named by file, line and column; --out keeps what it had
  const auto refused = [&](const std::string& args, const std::string& want) {
    const GearRun r = gear("quality " + args + " --out '" + (tmp / "q2").string() + "'");
    EXPECT_EQ(r.rc, 1) << args;
    EXPECT_NE(r.err.find(want), std::string::npos) << r.err;
    EXPECT_EQ(slurp(tmp / "q2/time_to_quality.csv"), earlier) << args;
  };
  const fs::path bad = tmp / "bad.csv";
  std::string text = earlier;
  text.replace(text.rfind(",20,") + 1, 2, "abc");  // the second row's wall_s
  std::ofstream(bad) << text;
  refused("--from-csv '" + bad.string() + "'", "bad.csv: line 3: column 'wall_s': 'abc' is not a number in [0, 1e+09]");
  std::ofstream(bad) << "run,label,k,steps\n";
  refused("--from-csv '" + bad.string() + "'", "bad.csv: line 1: not a time_to_quality.csv header");
  refused("--from-csv '" + (tmp / "q/time_to_quality.csv").string() + "' --run '" + run.string() +
              "' --scenario scenarios/smoke/flip.json",
          "its scenario columns differ from --scenario's");
  refused("--run '" + run.string() + "' --label a,b --scenario scenarios/smoke/hover.json",
          "--label 'a,b': no commas or newlines");
  refused("--from-csv '" + (tmp / "missing.csv").string() + "'", "--from-csv " + (tmp / "missing.csv").string());
  refused("--episodes 8", "give --run (with --scenario) or --from-csv");
}

}  // namespace
}  // namespace gear_cli_test
