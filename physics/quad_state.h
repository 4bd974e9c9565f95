// State of one quadrotor, read out of the simulator after each policy step.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gear::physics {

struct QuadState {
  Eigen::Vector3d p_w = Eigen::Vector3d(0, 0, 2);          // position, world (m)
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();           // velocity, world (m/s)
  Eigen::Quaterniond q_wb = Eigen::Quaterniond::Identity();// attitude, body to world
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();       // body rates, body (rad/s)
  Eigen::Vector4d motor_thrust_n = Eigen::Vector4d::Zero();// actual (lagged) motor thrusts (N)

  Eigen::Matrix3d R_wb() const { return q_wb.toRotationMatrix(); }
};

// Physical action: collective thrust and body-rate command (policy output after mapping)
struct QuadAction {
  double f_sum_n = 0.0;                                    // collective thrust (N), [0, f_max]
  Eigen::Vector3d omega_cmd_b = Eigen::Vector3d::Zero();   // body-rate command (rad/s)
};

}  // namespace gear::physics
