// The four primitives (SPEC §3): per-step reference, relative state (paper eq. 4),
// the five-factor reward, success, primary error, completion predicate.
//
// OWNER: the harness engineer. This file is a sketch of the contract the runner, the
// env, the sequencer (maneuver composition) and the geometric controller rely on; fill
// it in, keeping these names.
#pragma once
#include <Eigen/Core>

#include "harness/command.h"
#include "physics/quad_state.h"

namespace gear::harness {

// per-task constants with the SPEC defaults
struct TaskParams {
  double horizon_s = 0;  // 0: the task default (hover 5, flip 2.5, roll 4, rotate 5)
  double hover_pos_tol_m = 0.1;
  double hover_att_tol_rad = 0.17453292519943295;  // 10°
  double rotate_radius_m = 1.2;
  double rotate_radius_tol_m = 0.1;
  double flip_radius_m = 0.5;
  double flip_angle_rad = 3.141592653589793;  // success: cumulative pitch reaches this
  int flip_loops = 1;                          // completion predicate (sequencer)
  double roll_rate_rad_s = 15.0;
  double roll_brake_1_s = 3.0;
  double roll_tol_rad = 0.26;
};

// where a maneuver happens in the world (the sequencer sets these; scenarios draw them)
struct TaskGeometry {
  Eigen::Vector3d anchor_w = Eigen::Vector3d(0, 0, 2);  // hover target / flip+roll start
                                                        // point / rotate circle centre
  double psi_w = 0;                                     // hover yaw / maneuver plane yaw
};

// initial-state ranges for scenario starts
struct StartRanges {
  double hover_offset_m = 1.5;   // start offset from the hover target (ball radius)
  double tilt_rad = 0.2;         // initial tilt magnitude
  double speed_m_s = 0.2;        // initial speed magnitude
  double rate_rad_s = 0.2;       // initial body-rate magnitude
  double altitude_m = 2.0;       // anchor altitude (every start at z ≥ 1.5 m)
};

}  // namespace gear::harness
