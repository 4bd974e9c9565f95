// The four primitives: references, reward factors, running quantities, success and
// errors (definitions and decisions in harness/task.h).
#include "harness/task.h"

#include <algorithm>
#include <cmath>

namespace gear::harness {

namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kTwoPi = 6.283185307179586;

double wrap_pi(double a) {
  while (a > kPi) a -= kTwoPi;
  while (a <= -kPi) a += kTwoPi;
  return a;
}

Eigen::Matrix3d rot_z(double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

// attitude error to R_z(ψ): 2 arccos |q · q_des| (the hover shaping and success angle),
// evaluated as 2 atan2(|vec(q_rel)|, |w(q_rel)|), which stays accurate near zero
double yaw_attitude_error(const Eigen::Quaterniond& q, double psi) {
  const Eigen::Quaterniond q_des(Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond q_rel = q_des.conjugate() * q;
  return 2.0 * std::atan2(q_rel.vec().norm(), std::abs(q_rel.w()));
}

// rotate: horizontal tangent direction at heading ψ (body +y of a drone facing the centre)
Eigen::Vector3d tangent_at(double psi) { return {-std::sin(psi), std::cos(psi), 0.0}; }

// rotate: heading from p towards the centre c (fallback when p sits on the centre axis)
double heading_to_centre(const Eigen::Vector3d& p, const Eigen::Vector3d& c, double fallback) {
  const double dx = c.x() - p.x(), dy = c.y() - p.y();
  if (dx * dx + dy * dy < 1e-18) return fallback;
  return std::atan2(dy, dx);
}

}  // namespace

RelativeState relative_state(const physics::QuadState& s, const Reference& ref) {
  RelativeState r;
  const Eigen::Matrix3d R = s.R_wb();
  r.p_rel = R.transpose() * (ref.p_des_w - s.p_w);
  r.v_rel = R.transpose() * (ref.v_des_w - s.v_w);
  r.omega_rel = ref.omega_des_b - s.omega_b;
  r.R_rel = R.transpose() * rot_z(ref.psi_des);
  return r;
}

double default_horizon_s(Task t) {
  switch (t) {
    case Task::hover: return 5.0;
    case Task::flip: return 2.5;
    case Task::roll: return 4.0;
    case Task::rotate: return 5.0;
  }
  return 5.0;
}

std::string_view error_name(Task t) {
  switch (t) {
    case Task::hover: return "Hover.Err (m)";
    case Task::flip: return "Ang.Err (rad/s)";
    case Task::roll: return "Roll.Err (rad)";
    case Task::rotate: return "Vel.Err (m/s)";
  }
  return "?";
}

double TaskTracker::pitch_angle(const Eigen::Matrix3d& R_wb, double psi) {
  const Eigen::Vector3d z = R_wb.col(2);
  const double along = z.x() * std::cos(psi) + z.y() * std::sin(psi);
  return std::atan2(-along, z.z());
}

double TaskTracker::roll_angle(const Eigen::Matrix3d& R_wb, double psi) {
  const Eigen::Vector3d z = R_wb.col(2);
  const double lateral = -z.x() * std::sin(psi) + z.y() * std::cos(psi);
  return std::atan2(-lateral, z.z());
}

void TaskTracker::begin(const Command& cmd, const TaskGeometry& geometry,
                        const TaskParams& params, const physics::QuadState& s) {
  cmd_ = cmd;
  geo_ = geometry;
  params_ = params;
  horizon_s_ = params.horizon_s > 0 ? params.horizon_s : default_horizon_s(cmd.task);
  e_h_ = Eigen::Vector3d(std::cos(geo_.psi_w), std::sin(geo_.psi_w), 0);
  e_l_ = Eigen::Vector3d(-std::sin(geo_.psi_w), std::cos(geo_.psi_w), 0);
  loop_centre_w_ = geo_.anchor_w + Eigen::Vector3d(0, 0, params_.flip_radius_m);
  steps_ = 0;
  const Eigen::Matrix3d R = s.R_wb();
  pitch_wrapped_ = pitch_angle(R, geo_.psi_w);
  pitch0_ = pitch_ = pitch_wrapped_;
  roll_wrapped_ = roll_angle(R, geo_.psi_w);
  roll_ = roll_wrapped_;
  sum_radius_err_ = sum_speed_err_ = sum_rate_err_ = 0;
  loop_steps_ = 0;
  last_p_w_ = s.p_w;
  // the start state's errors: what an episode that ends before its first measured step
  // reports (an empty mean would read 0, a perfect score, and SCD would hide the failure)
  start_rate_err_ = std::abs(-s.omega_b.y() - cmd_.scalar);
  start_speed_err_ = std::abs(s.v_w.dot(tangent_at(heading_to_centre(s.p_w, geo_.anchor_w, geo_.psi_w))) - cmd_.scalar);
}

bool TaskTracker::looping() const {
  return cmd_.task == Task::flip && pitch_change_rad() < kTwoPi * params_.flip_loops;
}

void TaskTracker::update(const physics::QuadState& s) {
  ++steps_;
  last_p_w_ = s.p_w;
  const bool was_looping = looping();  // this step was flown under the loop reference
  const Eigen::Matrix3d R = s.R_wb();
  // unwrap the in-plane angles: one policy step turns far less than π (|ω| ≤ 60 rad/s)
  const double p = pitch_angle(R, geo_.psi_w);
  pitch_ += wrap_pi(p - pitch_wrapped_);
  pitch_wrapped_ = p;
  const double r = roll_angle(R, geo_.psi_w);
  roll_ += wrap_pi(r - roll_wrapped_);
  roll_wrapped_ = r;

  if (cmd_.task == Task::rotate) {
    const Eigen::Vector2d d = (s.p_w - geo_.anchor_w).head<2>();
    sum_radius_err_ += std::abs(d.norm() - params_.rotate_radius_m);
    const double psi = heading_to_centre(s.p_w, geo_.anchor_w, geo_.psi_w);
    sum_speed_err_ += std::abs(s.v_w.dot(tangent_at(psi)) - cmd_.scalar);
  } else if (was_looping) {
    sum_rate_err_ += std::abs(-s.omega_b.y() - cmd_.scalar);
    ++loop_steps_;
  }
}

double TaskTracker::remaining_turns() const {
  return cmd_.task == Task::roll ? cmd_.scalar - roll_ / kTwoPi : 0.0;
}

double TaskTracker::mean_radius_error_m() const {
  return steps_ > 0 ? sum_radius_err_ / steps_ : 0.0;
}
double TaskTracker::mean_speed_error_m_s() const {
  return steps_ > 0 ? sum_speed_err_ / steps_ : start_speed_err_;
}
double TaskTracker::mean_rate_error_rad_s() const {
  return loop_steps_ > 0 ? sum_rate_err_ / loop_steps_ : start_rate_err_;
}

Reference TaskTracker::reference(const physics::QuadState& s) const {
  Reference ref;
  ref.psi_des = geo_.psi_w;
  switch (cmd_.task) {
    case Task::hover:
      ref.p_des_w = geo_.anchor_w;
      break;
    case Task::rotate: {
      const double r = params_.rotate_radius_m;
      ref.psi_des = heading_to_centre(s.p_w, geo_.anchor_w, geo_.psi_w);
      const Eigen::Vector3d to_centre(std::cos(ref.psi_des), std::sin(ref.psi_des), 0);
      ref.p_des_w = geo_.anchor_w - r * to_centre;
      ref.v_des_w = cmd_.scalar * tangent_at(ref.psi_des);
      ref.omega_des_b = Eigen::Vector3d(0, 0, -cmd_.scalar / r);
      break;
    }
    case Task::flip: {
      if (!looping()) {  // loop complete: hover at the start point
        ref.p_des_w = geo_.anchor_w;
        break;
      }
      const double rf = params_.flip_radius_m;
      const Eigen::Vector3d d = s.p_w - loop_centre_w_;
      double a = d.dot(e_h_), b = d.z();
      const double n = std::hypot(a, b);
      if (n < 1e-9) {
        a = 0;
        b = -1;
      } else {
        a /= n;
        b /= n;
      }
      // u: unit vector from the loop centre to the nearest loop point (in the plane)
      const Eigen::Vector3d u = a * e_h_ + Eigen::Vector3d(0, 0, b);
      const Eigen::Vector3d tangent = -b * e_h_ + Eigen::Vector3d(0, 0, a);
      ref.p_des_w = loop_centre_w_ + rf * u;
      ref.v_des_w = cmd_.scalar * rf * tangent;
      ref.omega_des_b = Eigen::Vector3d(0, -cmd_.scalar, 0);
      break;
    }
    case Task::roll: {
      ref.p_des_w = geo_.anchor_w;
      const double n = remaining_turns();
      const double rate =
          std::min(params_.roll_rate_rad_s, params_.roll_brake_1_s * kTwoPi * std::abs(n));
      ref.omega_des_b = Eigen::Vector3d(n > 0 ? rate : (n < 0 ? -rate : 0.0), 0, 0);
      break;
    }
  }
  return ref;
}

RewardTerms TaskTracker::reward(const physics::QuadState& s, const RelativeState& rel) const {
  RewardTerms t;
  const double p2 = rel.p_rel.squaredNorm();
  const double v2 = rel.v_rel.squaredNorm();
  const double w2 = rel.omega_rel.squaredNorm();
  t.pos = kernel_h(p2, 1) + kernel_h(p2, 10);
  t.lin = kernel_h(v2, 1) + kernel_h(v2, 10) + kernel_h(v2, 100);
  t.ang = kernel_h(w2, 0.1) + kernel_h(w2, 1) + kernel_h(w2, 10);
  double cmd_err = 0;  // a_ach − a_cmd
  switch (cmd_.task) {
    case Task::hover: {
      const double ang = yaw_attitude_error(s.q_wb, geo_.psi_w);
      t.task = kernel_h(ang, 1) + kernel_h(ang, 10);
      break;
    }
    case Task::rotate: {
      const double psi = heading_to_centre(s.p_w, geo_.anchor_w, geo_.psi_w);
      cmd_err = s.v_w.dot(tangent_at(psi)) - cmd_.scalar;
      const double y2 = rel.p_rel.y() * rel.p_rel.y();
      t.task = kernel_h(y2, 0.1) + kernel_h(y2, 1);
      break;
    }
    case Task::flip:
      if (looping()) {
        cmd_err = -s.omega_b.y() - cmd_.scalar;
        t.task = 2.0;
      } else {  // recovery hover: command met, attitude kernel as for hover
        const double ang = yaw_attitude_error(s.q_wb, geo_.psi_w);
        t.task = kernel_h(ang, 1) + kernel_h(ang, 10);
      }
      break;
    case Task::roll: {
      cmd_err = roll_ / kTwoPi - cmd_.scalar;
      const double x = 1.0 - rel.R_rel(0, 0);
      t.task = kernel_h(x * x, 1) + kernel_h(x * x, 10);
      break;
    }
  }
  const double c2 = cmd_err * cmd_err;
  t.cmd = kernel_h(c2, 1) + kernel_h(c2, 10);
  return t;
}

double TaskTracker::obs_scalar() const {
  if (cmd_.task == Task::roll) return remaining_turns();
  if (cmd_.task == Task::flip && !looping()) return 0.0;
  return cmd_.scalar;
}

bool TaskTracker::complete(const physics::QuadState& s) const {
  switch (cmd_.task) {
    case Task::hover:
      return (s.p_w - geo_.anchor_w).norm() < params_.hover_pos_tol_m &&
             yaw_attitude_error(s.q_wb, geo_.psi_w) < params_.hover_att_tol_rad &&
             s.v_w.norm() < params_.hover_settle_speed_m_s &&
             s.omega_b.norm() < params_.hover_settle_rate_rad_s;
    case Task::flip: return pitch_change_rad() >= kTwoPi * params_.flip_loops;
    case Task::roll: return std::abs(roll_ - kTwoPi * cmd_.scalar) < params_.roll_tol_rad;
    case Task::rotate: return false;
  }
  return false;
}

bool TaskTracker::success(const physics::QuadState& s) const {
  switch (cmd_.task) {
    case Task::hover:
      return (s.p_w - geo_.anchor_w).norm() < params_.hover_pos_tol_m &&
             yaw_attitude_error(s.q_wb, geo_.psi_w) < params_.hover_att_tol_rad;
    case Task::flip: return pitch_change_rad() >= params_.flip_angle_rad;
    case Task::roll: return std::abs(roll_ - kTwoPi * cmd_.scalar) < params_.roll_tol_rad;
    case Task::rotate: return steps_ > 0 && mean_radius_error_m() < params_.rotate_radius_tol_m;
  }
  return false;
}

double TaskTracker::error(const physics::QuadState& s) const {
  switch (cmd_.task) {
    case Task::hover: return (s.p_w - geo_.anchor_w).norm();
    case Task::flip: return mean_rate_error_rad_s();
    case Task::roll: return std::abs(roll_ - kTwoPi * cmd_.scalar);
    case Task::rotate: return mean_speed_error_m_s();
  }
  return 0;
}

double TaskTracker::last_error() const {
  physics::QuadState last;  // error() reads the position only; the rest are running sums
  last.p_w = last_p_w_;
  return error(last);
}

ExitStatus TaskTracker::exit_status(ExitStatus physics_status,
                                    const physics::QuadState& s) const {
  if (physics_status != ExitStatus::running) return physics_status;
  return success(s) ? ExitStatus::success : ExitStatus::timeout;
}

int TaskTracker::horizon_steps(double policy_dt_s) const {
  return std::max(1, static_cast<int>(std::lround(horizon_s_ / policy_dt_s)));
}

}  // namespace gear::harness
