// End-to-end tests of cli/cmd_fly.cpp's argument rules: repetitions without --randomize
// would all be one identical flight, so they are refused with a message saying so.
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

}  // namespace
