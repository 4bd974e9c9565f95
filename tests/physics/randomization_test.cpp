// Tests of physics/randomization.cpp: per-episode airframe randomisation.
#include "physics/randomization.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace gear::physics {
namespace {

TEST(Randomization, LevelZeroIsTheNominal) {
  Rng rng(1);
  const QuadParams n = gear_fpv();
  const QuadParams p = randomize(n, DomainRandomization{}, 0.0, rng);
  EXPECT_EQ(p.dynamics.mass_kg, n.dynamics.mass_kg);
  EXPECT_EQ(p.dynamics.inertia_kgm2, n.dynamics.inertia_kgm2);
  EXPECT_EQ(p.dynamics.motor_f_max_n, n.dynamics.motor_f_max_n);
  EXPECT_EQ(p.dynamics.motor_tau_s, n.dynamics.motor_tau_s);
  EXPECT_EQ(p.dynamics.drag_n_s_per_m, n.dynamics.drag_n_s_per_m);
}

TEST(Randomization, WithinBoundsIsotropicDragAndValid) {
  Rng rng(7);
  const QuadParams n = gear_fpv();
  const DomainRandomization dr;
  double mass_lo = 1e9, mass_hi = 0;
  for (int k = 0; k < 2000; ++k) {
    const double level = rng.uniform();
    const QuadParams p = randomize(n, dr, level, rng);
    ASSERT_NO_THROW(validate(p));
    const double w = 0.1 * level + 1e-12;
    EXPECT_LE(std::abs(p.dynamics.mass_kg / n.dynamics.mass_kg - 1), w);
    EXPECT_LE(std::abs(p.dynamics.motor_f_max_n / n.dynamics.motor_f_max_n - 1), w);
    EXPECT_LE(std::abs(p.dynamics.motor_tau_s / n.dynamics.motor_tau_s - 1), w);
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(std::abs(p.dynamics.inertia_kgm2[a] / n.dynamics.inertia_kgm2[a] - 1), w);
      EXPECT_LE(std::abs(p.dynamics.drag_n_s_per_m[a] / n.dynamics.drag_n_s_per_m[a] - 1), w);
    }
    EXPECT_EQ(p.dynamics.drag_n_s_per_m.x(), p.dynamics.drag_n_s_per_m.y());  // SO(2) needs it
    if (level > 0.9) {
      mass_lo = std::min(mass_lo, p.dynamics.mass_kg);
      mass_hi = std::max(mass_hi, p.dynamics.mass_kg);
    }
  }
  // the range is actually used, not just bounded
  EXPECT_LT(mass_lo, 0.46 * 0.92);
  EXPECT_GT(mass_hi, 0.46 * 1.08);
}

TEST(Randomization, SameSeedSameDraw) {
  Rng a(42), b(42), c(43);
  const QuadParams pa = randomize(gear_fpv(), {}, 1.0, a);
  const QuadParams pb = randomize(gear_fpv(), {}, 1.0, b);
  const QuadParams pc = randomize(gear_fpv(), {}, 1.0, c);
  EXPECT_EQ(pa.dynamics.mass_kg, pb.dynamics.mass_kg);
  EXPECT_EQ(pa.dynamics.inertia_kgm2, pb.dynamics.inertia_kgm2);
  EXPECT_NE(pa.dynamics.mass_kg, pc.dynamics.mass_kg);
}

TEST(Randomization, BadLevelOrWidthRejected) {
  Rng rng(0);
  EXPECT_THROW(randomize(gear_fpv(), {}, 3.5, rng), std::invalid_argument);
  EXPECT_THROW(randomize(gear_fpv(), {}, -0.1, rng), std::invalid_argument);
  DomainRandomization dr;
  dr.mass = 1.0;
  try {
    randomize(gear_fpv(), dr, 1.0, rng);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mass"), std::string::npos);
  }
}

// scenarios may go beyond level 1 while every factor stays positive
TEST(Randomization, LevelAboveOneWithinTheSpreadBound) {
  Rng rng(3);
  DomainRandomization dr{0.3, 0.3, 0.3, 0.3, 0.3};
  const QuadParams n = gear_fpv();
  for (int k = 0; k < 200; ++k) {
    const QuadParams p = randomize(n, dr, 3.0, rng);
    EXPECT_GE(p.dynamics.mass_kg, n.dynamics.mass_kg * 0.1 - 1e-12);
    EXPECT_LE(p.dynamics.mass_kg, n.dynamics.mass_kg * 1.9 + 1e-12);
  }
  dr.mass = 0.31;  // 3 × 0.31 = 0.93 > 0.9
  EXPECT_THROW(randomize(n, dr, 3.0, rng), std::invalid_argument);
}

TEST(Randomization, ScaledShiftsTheNominalAirframe) {
  const QuadParams n = gear_fpv();
  AirframeScale s;
  s.mass = 1.25;
  s.motor_tau = 2.0;
  s.drag = 0.5;
  const QuadParams p = scaled(n, s);
  EXPECT_DOUBLE_EQ(p.dynamics.mass_kg, 1.25 * n.dynamics.mass_kg);
  EXPECT_DOUBLE_EQ(p.dynamics.motor_tau_s, 2.0 * n.dynamics.motor_tau_s);
  EXPECT_DOUBLE_EQ(p.dynamics.drag_n_s_per_m.z(), 0.5 * n.dynamics.drag_n_s_per_m.z());
  EXPECT_EQ(p.dynamics.inertia_kgm2, n.dynamics.inertia_kgm2);
  EXPECT_NEAR(thrust_to_weight(p), thrust_to_weight(n) / 1.25, 1e-12);
  s.mass = 0;
  EXPECT_THROW(scaled(n, s), std::invalid_argument);
}

}  // namespace
}  // namespace gear::physics
