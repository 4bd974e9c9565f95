// One Bullet dynamics world holding many independent rigid bodies (the only header of the
// plant; only physics/bullet_world.cpp includes Bullet). Bodies never interact: collision
// group and mask are 0, so there are no pairs, no contacts and no constraints. Deactivation
// is disabled, the gyroscopic term is on (implicit, body frame) and every step is a fixed
// dt. Bullet's float build: the state lives in single precision inside Bullet.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

namespace gear::physics {

// How the gyroscopic term -ω × Jω enters Bullet's velocity update.
//  momentum_conserving: before Bullet's solver integrates the applied torques, the
//    torque-free body rate is advanced by the discrete Euler-Poincaré step
//    J ω' = exp(-dt [ω']×) J ω (solved by fixed-point iteration). Bullet then rotates the
//    body by exp(dt [ω']×), so with no torque the world-frame angular momentum R J ω is
//    conserved exactly (up to float rounding). Default.
//  bullet_implicit_body: Bullet's BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY (one Newton step of
//    implicit Euler). First order: at 10 rad/s about a non-principal axis, 1 ms steps, the
//    world-frame momentum of this airframe wanders by 1.2e-3 to 2.7e-3 (relative) in 1 s.
enum class Gyroscopic { momentum_conserving, bullet_implicit_body };

// float snapshot of one body, read on the hot path
struct BodyFrame {
  float R_wb[9];     // body to world, row-major
  float v_w[3];      // linear velocity, world (m/s)
  float omega_w[3];  // angular velocity, world (rad/s)
};

class BulletWorld {
 public:
  // gravity along world -z
  explicit BulletWorld(double gravity_m_s2, Gyroscopic gyro = Gyroscopic::momentum_conserving);
  ~BulletWorld();
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  // adds a body (enabled) with mass and principal inertia (body frame); returns its handle
  int add_body(double mass_kg, const Eigen::Vector3d& inertia_kgm2);
  int size() const;

  void set_mass(int b, double mass_kg, const Eigen::Vector3d& inertia_kgm2);
  void set_state(int b, const Eigen::Vector3d& p_w, const Eigen::Vector3d& v_w,
                 const Eigen::Quaterniond& q_wb, const Eigen::Vector3d& omega_b);
  void get_state(int b, Eigen::Vector3d& p_w, Eigen::Vector3d& v_w, Eigen::Quaterniond& q_wb,
                 Eigen::Vector3d& omega_b) const;

  // disabled bodies are taken out of the dynamics world: not integrated, state frozen
  void set_enabled(int b, bool enabled);
  bool enabled(int b) const;
  // Bullet's own activation flag (a sleeping body would not be integrated)
  bool awake(int b) const;

  // hot path: read the kinematics, then set the external force and torque (world frame,
  // about the centre of mass) for the next step; gravity is added by the world
  void read(int b, BodyFrame& out) const;
  void apply(int b, const float force_w[3], const float torque_w[3]);

  // one fixed step of dt for every enabled body; clears the applied forces afterwards
  void step(double dt_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gear::physics
