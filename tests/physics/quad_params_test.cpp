// Tests of physics/quad_params.cpp: presets and parameter validation.
#include "physics/quad_params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

namespace gear::physics {
namespace {

// the message of the std::invalid_argument thrown by validate(p), or "" if none
std::string rejection(const QuadParams& p) {
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(QuadParams, GearFpvMatchesSpec) {
  const QuadParams p = gear_fpv();
  EXPECT_NO_THROW(validate(p));
  EXPECT_EQ(p.name, "gear_fpv");
  EXPECT_DOUBLE_EQ(p.dynamics.mass_kg, 0.46);
  EXPECT_DOUBLE_EQ(p.dynamics.diagonal_m, 0.149);
  EXPECT_NEAR(p.f_max_total_n(), 18.50, 1e-12);
  EXPECT_NEAR(p.f_max_total_n() / p.hover_thrust_n(), 4.1, 0.01);
  EXPECT_EQ(p.dynamics.inertia_kgm2, Eigen::Vector3d(5e-4, 7e-4, 8e-4));
  EXPECT_DOUBLE_EQ(p.dynamics.motor_tau_s, 0.017);
  EXPECT_DOUBLE_EQ(p.dynamics.yaw_moment_m, 0.05);
  EXPECT_EQ(p.dynamics.drag_n_s_per_m, Eigen::Vector3d(0.45, 0.45, 0.2));
  EXPECT_EQ(p.control.substeps, 10);
  EXPECT_DOUBLE_EQ(p.control.policy_dt_s, 0.01);
  EXPECT_DOUBLE_EQ(p.control.omega_cmd_max_rad_s, 20.0);
  EXPECT_DOUBLE_EQ(p.termination.min_altitude_m, 0.2);
}

TEST(QuadParams, CrazyflieIsAValidSmallAirframe) {
  const QuadParams p = crazyflie();
  EXPECT_NO_THROW(validate(p));
  EXPECT_DOUBLE_EQ(p.dynamics.mass_kg, 0.033);
  EXPECT_GT(p.f_max_total_n() / p.hover_thrust_n(), 1.5);
  EXPECT_LT(p.dynamics.inertia_kgm2.maxCoeff(), 1e-4);
}

TEST(QuadParams, PresetByName) {
  EXPECT_EQ(preset("gear_fpv").name, "gear_fpv");
  EXPECT_EQ(preset("crazyflie").name, "crazyflie");
  try {
    preset("hummingbird");
    FAIL() << "unknown preset accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("hummingbird"), std::string::npos) << m;
    EXPECT_NE(m.find("gear_fpv"), std::string::npos) << m;
    EXPECT_NE(m.find("crazyflie"), std::string::npos) << m;
  }
}

struct BadCase {
  const char* field;        // expected in the message
  const char* value;        // expected in the message
  std::function<void(QuadParams&)> edit;
};

TEST(QuadParams, BadParametersAreRejectedNamingFieldAndValue) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const BadCase cases[] = {
      {"dynamics.mass_kg", "-0.46", [](QuadParams& p) { p.dynamics.mass_kg = -0.46; }},
      {"dynamics.mass_kg", "= 0", [](QuadParams& p) { p.dynamics.mass_kg = 0.0; }},
      {"dynamics.mass_kg", "nan", [&](QuadParams& p) { p.dynamics.mass_kg = nan; }},
      {"dynamics.motor_f_max_n", "= 0", [](QuadParams& p) { p.dynamics.motor_f_max_n = 0.0; }},
      {"dynamics.motor_f_max_n", "-1", [](QuadParams& p) { p.dynamics.motor_f_max_n = -1.0; }},
      {"dynamics.motor_f_max_n", "thrust-to-weight",
       [](QuadParams& p) { p.dynamics.motor_f_max_n = 1.0; }},  // 4 N < 4.51 N hover
      {"dynamics.inertia_kgm2[1]", "nan", [&](QuadParams& p) { p.dynamics.inertia_kgm2[1] = nan; }},
      {"dynamics.inertia_kgm2[0]", "-0.0005",
       [](QuadParams& p) { p.dynamics.inertia_kgm2[0] = -5e-4; }},
      {"dynamics.inertia_kgm2[2]", "sum of the other two",
       [](QuadParams& p) { p.dynamics.inertia_kgm2[2] = 2e-3; }},
      {"dynamics.motor_tau_s", "= 0", [](QuadParams& p) { p.dynamics.motor_tau_s = 0.0; }},
      {"dynamics.drag_n_s_per_m[2]", "nan", [&](QuadParams& p) { p.dynamics.drag_n_s_per_m[2] = nan; }},
      {"dynamics.drag_n_s_per_m[0]", "-0.1",
       [](QuadParams& p) { p.dynamics.drag_n_s_per_m[0] = -0.1; }},
      {"dynamics.diagonal_m", "= 0", [](QuadParams& p) { p.dynamics.diagonal_m = 0.0; }},
      {"dynamics.yaw_moment_m", "inf",
       [](QuadParams& p) { p.dynamics.yaw_moment_m = std::numeric_limits<double>::infinity(); }},
      {"dynamics.gravity_m_s2", "-9.81", [](QuadParams& p) { p.dynamics.gravity_m_s2 = -9.81; }},
      {"rate.kp_1_s[0]", "= 0", [](QuadParams& p) { p.rate.kp_1_s[0] = 0.0; }},
      {"rate.ki_1_s2[2]", "nan", [&](QuadParams& p) { p.rate.ki_1_s2[2] = nan; }},
      {"control.substeps", "= 0", [](QuadParams& p) { p.control.substeps = 0; }},
      {"control.policy_dt_s", "-0.01", [](QuadParams& p) { p.control.policy_dt_s = -0.01; }},
      {"termination.min_altitude_m", "nan", [&](QuadParams& p) { p.termination.min_altitude_m = nan; }},
      {"termination.omega_sanity_rad_s", "= 0",
       [](QuadParams& p) { p.termination.omega_sanity_rad_s = 0.0; }},
  };
  for (const BadCase& c : cases) {
    QuadParams p = gear_fpv();
    c.edit(p);
    const std::string m = rejection(p);
    ASSERT_FALSE(m.empty()) << c.field << " not rejected";
    EXPECT_NE(m.find(c.field), std::string::npos) << m;
    EXPECT_NE(m.find(c.value), std::string::npos) << m;
    EXPECT_NE(m.find("gear_fpv"), std::string::npos) << m;  // names the parameter set
  }
}

}  // namespace
}  // namespace gear::physics
