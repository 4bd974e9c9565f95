// End-to-end tests of cli/cmd_fly.cpp's argument rules and outputs: repetitions without
// --randomize would all be one identical flight, so they are refused with a message saying
// so; --out is replaced all or nothing (no stale file of an earlier run survives), and a
// non-empty folder that is not a fly output is refused untouched; a flight that ends at
// once still gets its outcome. Also gear render's --out, through the same staging
// (cli/cmd_render.cpp).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "gear_cli.h"

namespace {

using namespace gear_cli_test;
using nlohmann::json;

class Fly : public GearCli {};

TEST_F(Fly, RepetitionsNeedRandomize) {
  const std::string base = "fly --policy geometric --sequence scenarios/sequences/combo.json --no-plots --out '";
  const GearRun same = gear(base + (tmp / "a").string() + "' --episodes 3");
  EXPECT_EQ(same.rc, 1);
  EXPECT_NE(same.err.find("without --randomize would fly the same flight"), std::string::npos) << same.err;
  EXPECT_FALSE(fs::exists(tmp / "a"));
  const GearRun rnd = gear(base + (tmp / "b").string() + "' --episodes 2 --randomize");
  EXPECT_EQ(rnd.rc, 0) << rnd.err;
}

TEST_F(Fly, OutIsReplacedWholeAndForeignFoldersAreRefused) {
  const fs::path out = tmp / "fly";
  const std::string base = "fly --policy geometric --sequence scenarios/sequences/combo.json --no-plots --out '";
  ASSERT_EQ(gear(base + out.string() + "'").rc, 0);
  std::ofstream(out / "stale.txt") << "from before";
  const GearRun again = gear(base + out.string() + "'");
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_TRUE(fs::exists(out / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  fs::create_directories(tmp / "mine");
  std::ofstream(tmp / "mine" / "notes.txt") << "keep";
  const GearRun foreign = gear(base + (tmp / "mine").string() + "'");
  EXPECT_EQ(foreign.rc, 1);
  EXPECT_NE(foreign.err.find("without outcome.json"), std::string::npos) << foreign.err;
  EXPECT_EQ(slurp(tmp / "mine" / "notes.txt"), "keep");
  // gear render: the same rules, with render.json as its mark
  const GearRun r = gear("render --trajectory '" + (out / "trajectory.csv").string() + "' --no-video --frames --strip 0 --fps 5 --size 64x48 --out '" +
                         (tmp / "mine").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("without render.json"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(tmp / "mine" / "notes.txt"), "keep");
}

// every recorded repetition lands in trajectory.csv, told apart by its repetition column;
// gear render picks one (0 by default) and names the ones the file holds when asked for
// another
TEST_F(Fly, TrajectoryHoldsEveryRecordedRepetition) {
  const fs::path out = tmp / "fly";
  const GearRun r = gear("fly --policy geometric --sequence scenarios/sequences/combo.json --episodes 3 "
                         "--randomize --record 3 --no-plots --out '" + out.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto rep = csv_column(out / "trajectory.csv", "repetition");
  ASSERT_FALSE(rep.empty());
  EXPECT_EQ(rep.front(), 0);
  EXPECT_EQ(rep.back(), 2);
  EXPECT_EQ(std::count(rep.begin(), rep.end(), 1.0), std::count(rep.begin(), rep.end(), 0.0));
  const std::string render = "render --trajectory '" + (out / "trajectory.csv").string() +
                             "' --no-video --frames --strip 0 --fps 5 --size 64x48 --out '";
  const GearRun two = gear(render + (tmp / "r2").string() + "' --repetition 2");
  EXPECT_EQ(two.rc, 0) << two.err;
  EXPECT_TRUE(fs::exists(tmp / "r2" / "frames" / "frame_00000.png"));
  // a second render into the same folder replaces it whole: no stale frames stay
  const GearRun strip_only = gear("render --trajectory '" + (out / "trajectory.csv").string() +
                                  "' --no-video --strip 2 --fps 5 --size 64x48 --out '" + (tmp / "r2").string() + "'");
  EXPECT_EQ(strip_only.rc, 0) << strip_only.err;
  EXPECT_FALSE(fs::exists(tmp / "r2" / "frames"));
  EXPECT_TRUE(fs::exists(tmp / "r2" / "strip.png"));
  const GearRun five = gear(render + (tmp / "r5").string() + "' --repetition 5");
  EXPECT_EQ(five.rc, 1);
  EXPECT_NE(five.err.find("no repetition 5 (the log holds repetitions 0, 1, 2)"), std::string::npos) << five.err;
  EXPECT_FALSE(fs::exists(tmp / "r5"));
  // frames only on request; a render that would write nothing is refused
  const GearRun nothing = gear("render --trajectory '" + (out / "trajectory.csv").string() +
                               "' --no-video --strip 0 --out '" + (tmp / "r0").string() + "'");
  EXPECT_EQ(nothing.rc, 1);
  EXPECT_NE(nothing.err.find("writes nothing"), std::string::npos) << nothing.err;
  EXPECT_FALSE(fs::exists(tmp / "r0"));
  // the default: an H.264 video (or mp4v with a note) and no frames
  const GearRun video = gear("render --trajectory '" + (out / "trajectory.csv").string() +
                             "' --strip 0 --fps 10 --size 64x48 --out '" + (tmp / "rv").string() + "'");
  ASSERT_EQ(video.rc, 0) << video.err;
  EXPECT_TRUE(fs::exists(tmp / "rv" / "flight.mp4"));
  EXPECT_FALSE(fs::exists(tmp / "rv" / "frames"));
  const json rj = json::parse(slurp(tmp / "rv" / "render.json"));
  EXPECT_TRUE(rj["codec"] == "avc1" || (rj["codec"] == "mp4v" && !rj["codec_note"].get<std::string>().empty()))
      << rj.dump();
}

}  // namespace

// a policy whose outputs overflow at once (every weight 1e30, the file's checksum made
// good): its flights end at the first step; fly still writes the outcome, and leaves the
// plots out with a note instead of failing after the flights
TEST_F(Fly, AFlightThatEndsAtOnceGivesAnOutcomeWithoutPlots) {
  std::string bytes = slurp(kSrc + "/policies/emlp-film/seed1/policy");
  ASSERT_GT(bytes.size(), 24u);
  std::uint64_t header = 0;
  std::memcpy(&header, bytes.data() + 8, 8);
  const float huge = 1e30f;
  for (std::size_t at = 16 + header; at + 4 <= bytes.size() - 8; at += 4) std::memcpy(&bytes[at], &huge, 4);
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64 of everything before the checksum
  for (std::size_t i = 0; i < bytes.size() - 8; ++i) {
    h ^= static_cast<unsigned char>(bytes[i]);
    h *= 1099511628211ULL;
  }
  std::memcpy(&bytes[bytes.size() - 8], &h, 8);
  const fs::path policy = tmp / "diverges";
  std::ofstream(policy, std::ios::binary) << bytes;
  const fs::path out = tmp / "fly";
  const GearRun r = gear("fly --policy '" + policy.string() + "' --sequence scenarios/sequences/combo.json --out '" +
                         out.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("gear: note: no recorded repetition lasted two samples"), std::string::npos) << r.err;
  const json o = json::parse(slurp(out / "outcome.json"));
  EXPECT_EQ(o.at("exit_counts").at("nan"), 1) << o.dump();
  EXPECT_FALSE(fs::exists(out / "fly_projections.png"));
}
