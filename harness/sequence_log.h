// The flight log of a maneuver sequence: one row per policy step, written by `gear fly`
// as CSV and read back by `gear render` and the fly plots. Columns (header line first):
//   t, px, py, pz, vx, vy, vz, qw, qx, qy, qz, wx, wy, wz, f1, f2, f3, f4, step, task,
//   scalar, px_des, py_des, pz_des, repetition
// (SI units, world frame for p/v, body frame for ω, q = body-to-world, f = motor thrusts
// in N, step = index of the active sequence step, task = its name, repetition = which
// flight of `gear fly --episodes N`: the recorded ones follow each other, t restarting).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "harness/command.h"

namespace gear::harness {

struct FlightSample {
  double t_s = 0;                                            // since sequence start (s)
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();             // position, world (m)
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();             // velocity, world (m/s)
  Eigen::Quaterniond q_wb = Eigen::Quaterniond::Identity();  // attitude, body to world
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();         // body rates (rad/s)
  Eigen::Vector4d motor_thrust_n = Eigen::Vector4d::Zero();  // motor thrusts (N)
  int step = 0;                                              // active sequence step
  Command cmd;                                               // its command
  Eigen::Vector3d p_des_w = Eigen::Vector3d::Zero();         // task reference (m)
};

struct FlightLogError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// one flight (repetition 0), or several (logs[r] is repetition r)
void write_flight_csv(std::ostream& out, const std::vector<FlightSample>& samples);
void write_flight_csv(std::ostream& out, const std::vector<std::vector<FlightSample>>& logs);
// strict reader of one repetition (a file without the column is repetition 0):
// t, px..pz, qw..qz, f1..f4 and step are required, the rest optional; a bad cell throws
// FlightLogError naming file, line and column; t must increase within the repetition;
// a repetition the file does not hold is an error naming those it does
std::vector<FlightSample> read_flight_csv(const std::string& path, int repetition = 0);

}  // namespace gear::harness
