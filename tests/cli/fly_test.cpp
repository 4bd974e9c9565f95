// End-to-end tests of cli/cmd_fly.cpp's argument rules and outputs: repetitions without
// --randomize would all be one identical flight, so they are refused with a message saying
// so; --out is replaced all or nothing (no stale file of an earlier run survives), and a
// non-empty folder that is not a fly output is refused untouched. Also gear render's
// --out, through the same staging (cli/cmd_render.cpp).
#include "gear_cli.h"

namespace {

using namespace gear_cli_test;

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
  const GearRun r = gear("render --trajectory '" + (out / "trajectory.csv").string() + "' --no-video --strip 0 --fps 5 --size 64x48 --out '" +
                         (tmp / "mine").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("without render.json"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(tmp / "mine" / "notes.txt"), "keep");
}

}  // namespace
