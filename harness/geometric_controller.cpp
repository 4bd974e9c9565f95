// The reference controller `geometric` (see harness/geometric_controller.h for the laws).
// All vectors are in the current body frame; "up" is world up expressed in body.
#include "harness/geometric_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include "harness/observation.h"

namespace gear::harness {

namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kTwoPi = 6.283185307179586;

struct Decoded {
  Eigen::Vector3d p, v, w;
  Eigen::Matrix3d R_rel;
  Task task = Task::hover;
  double scalar = 0;
};

Decoded decode(const float* o) {
  Decoded d;
  for (int k = 0; k < 3; ++k) {
    d.p[k] = o[obs::kPRel + k];
    d.v[k] = o[obs::kVRel + k];
    d.w[k] = o[obs::kOmegaRel + k];
  }
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) d.R_rel(r, c) = o[obs::kRRel + 3 * c + r];
  int best = 0;
  for (int k = 1; k < kTaskCount; ++k)
    if (o[obs::kCmd + k] > o[obs::kCmd + best]) best = k;
  d.task = kAllTasks[best];
  d.scalar = o[obs::kCmdScalar];
  return d;
}

double clamp_abs(double x, double m) { return std::clamp(x, -m, m); }

}  // namespace

std::unique_ptr<Policy> make_geometric_policy(const Scenario& scenario) {
  return std::make_unique<GeometricController>(physics::preset(scenario.preset),
                                               scenario.task_params);
}

GeometricController::GeometricController(const physics::QuadParams& nominal,
                                         const TaskParams& task, const GeometricGains& gains)
    : nominal_(nominal), task_(task), k_(gains) {
  physics::validate(nominal_);
}

void GeometricController::act(const Eigen::Ref<const Eigen::MatrixXf>& obs_in,
                              Eigen::Ref<Eigen::MatrixXf> action) const {
  Eigen::MatrixXf none(0, 0);
  act_columns(obs_in, none, action);
}

void GeometricController::act_with_memory(const Eigen::Ref<const Eigen::MatrixXf>& obs_in,
                                          Eigen::Ref<Eigen::MatrixXf> memory,
                                          Eigen::Ref<Eigen::MatrixXf> action) const {
  if (memory.rows() != memory_dim() || memory.cols() != obs_in.cols())
    throw std::invalid_argument("GeometricController::act_with_memory: memory must be 3 x " +
                                std::to_string(obs_in.cols()));
  act_columns(obs_in, memory, action);
}

void GeometricController::act_columns(const Eigen::Ref<const Eigen::MatrixXf>& obs_in,
                                      Eigen::Ref<Eigen::MatrixXf> memory,
                                      Eigen::Ref<Eigen::MatrixXf> action) const {
  static_assert(obs::kActorDim == 27 && obs::kActionDim == 4, "message below");
  if (obs_in.rows() != obs::kActorDim || action.rows() != obs::kActionDim ||
      action.cols() != obs_in.cols()) {
    std::string msg = "GeometricController::act: obs must be 27 x B and action 4 x B, got ";
    msg += std::to_string(obs_in.rows());
    msg += " x ";
    msg += std::to_string(obs_in.cols());
    msg += " and ";
    msg += std::to_string(action.rows());
    msg += " x ";
    msg += std::to_string(action.cols());
    throw std::invalid_argument(msg);
  }
  for (Eigen::Index i = 0; i < obs_in.cols(); ++i) {
    float col[obs::kActorDim];
    for (int k = 0; k < obs::kActorDim; ++k) col[k] = obs_in(k, i);
    const Eigen::Vector4d a = act_one(col, memory.size() ? memory.col(i).data() : nullptr);
    for (int k = 0; k < obs::kActionDim; ++k) action(k, i) = static_cast<float>(a[k]);
  }
}

Eigen::Vector4d GeometricController::act_one(const float* o, float* integral) const {
  const Decoded d = decode(o);
  const double m = nominal_.dynamics.mass_kg;
  const double g = nominal_.dynamics.gravity_m_s2;
  const double f_max = nominal_.f_max_total_n();
  const Eigen::Vector3d up = d.R_rel.col(2);
  const Eigen::Vector3d head = d.R_rel.col(0);  // maneuver heading / roll axis / to centre
  const Eigen::Vector3d lat = d.R_rel.col(1);   // plane normal / rotate tangent
  // world up in body a little ahead (motor lag + half a step) while spinning at `rate`:
  // thrust switched on by the present attitude would arrive rotated by the lag
  const double lead_s = nominal_.dynamics.motor_tau_s + 0.5 * nominal_.control.policy_dt_s;
  auto up_ahead = [&](const Eigen::Vector3d& rate) {
    const double w = rate.norm();
    if (w < 1e-9) return up;
    return Eigen::Vector3d(Eigen::AngleAxisd(-w * lead_s, rate / w) * up);
  };

  // desired force f_b (body) → collective thrust along the current axis + rate command
  // that tilts towards f_b and turns the heading onto `heading`
  auto track_force = [&](const Eigen::Vector3d& f_b, const Eigen::Vector3d& heading,
                         const Eigen::Vector3d& rate_ff) {
    Eigen::Vector3d rate = rate_ff;
    const double fn = f_b.norm();
    if (fn > 1e-9) {
      const Eigen::Vector3d z_d = f_b / fn;
      const double angle = std::acos(std::clamp(z_d.z(), -1.0, 1.0));
      const Eigen::Vector2d axis(-z_d.y(), z_d.x());
      if (axis.norm() > 1e-9)
        rate.head<2>() += k_.k_tilt_1_s * angle * axis.normalized();
      else if (z_d.z() < 0)
        rate.x() += k_.k_tilt_1_s * kPi;
    }
    const double yaw_err = std::atan2(heading.y(), heading.x());
    rate.z() += clamp_abs(k_.k_yaw_1_s * yaw_err, k_.yaw_rate_max_rad_s);
    const double thrust = std::clamp(f_b.z(), k_.track_thrust_min_frac * f_max, f_max);
    return std::pair<double, Eigen::Vector3d>(thrust, rate);
  };

  // integral action: ∫ p dt in the reference frame (x, y horizontal, z up), clamped
  auto integral_accel = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& v) -> Eigen::Vector3d {
    if (!integral) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d p_ref = d.R_rel.transpose() * p;
    const double dt = nominal_.control.policy_dt_s;
    const Eigen::Vector3d ki(k_.ki_xy_1_s3, k_.ki_xy_1_s3, k_.ki_z_1_s3);
    const Eigen::Vector3d lim(k_.a_int_xy_max_m_s2, k_.a_int_xy_max_m_s2, k_.a_int_z_max_m_s2);
    Eigen::Vector3d a_ref;
    for (int k = 0; k < 3; ++k) {
      double I = integral[k];
      if (p.norm() < k_.integral_zone_m && v.norm() < k_.integral_speed_m_s) I += p_ref[k] * dt;
      I = std::clamp(I, -lim[k] / ki[k], lim[k] / ki[k]);
      integral[k] = static_cast<float>(I);
      a_ref[k] = ki[k] * I;
    }
    return d.R_rel * a_ref;  // back into the body frame
  };

  // hover law: PD on the relative state, stiffer vertically (+ the integral term)
  auto hover_force = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
    const Eigen::Vector3d a_i = integral_accel(p, v);
    const double pz = p.dot(up), vz = v.dot(up), a_iz = a_i.dot(up);
    Eigen::Vector3d a_h = k_.kp_xy_1_s2 * (p - pz * up) + k_.kd_xy_1_s * (v - vz * up) +
                          (a_i - a_iz * up);
    const double a_z =
        std::clamp(k_.kp_z_1_s2 * pz + k_.kd_z_1_s * vz + a_iz, -0.8 * g, 2.0 * g);
    const double a_h_max =
        std::min(k_.a_xy_max_m_s2, std::tan(k_.hover_tilt_max_rad) * (a_z + g));
    if (a_h.norm() > a_h_max) a_h *= a_h_max / a_h.norm();
    return Eigen::Vector3d(m * (a_h + (a_z + g) * up));
  };

  double thrust = 0;
  Eigen::Vector3d rate = Eigen::Vector3d::Zero();
  switch (d.task) {
    case Task::hover: {
      std::tie(thrust, rate) = track_force(hover_force(d.p, d.v), head, Eigen::Vector3d::Zero());
      break;
    }
    case Task::rotate: {
      const double r = task_.rotate_radius_m;
      const double v_cmd = d.scalar;
      // achieved tangential speed: v_b·lat = v_cmd − v_rel·lat
      const double v_t = v_cmd - d.v.dot(lat);
      const double pz = d.p.dot(up), vz = d.v.dot(up);
      const double a_z = std::clamp(k_.kp_z_1_s2 * pz + k_.kd_z_1_s * vz, -0.8 * g, 2.0 * g);
      const double a_total = k_.thrust_margin * f_max / m;
      const double a_max = std::sqrt(std::max(0.0, a_total * a_total - (g + a_z) * (g + a_z)));
      // radial first (centripetal for the speed actually flown), then tangential
      const double drag = nominal_.dynamics.drag_n_s_per_m.x() / m;
      double a_rad = v_t * v_t / r + k_.kp_rot_1_s2 * d.p.dot(head) + k_.kd_rot_1_s * d.v.dot(head);
      a_rad = clamp_abs(a_rad, a_max);
      double a_tan = k_.kd_rot_1_s * d.v.dot(lat) + drag * v_t;
      a_tan = clamp_abs(a_tan, std::sqrt(std::max(0.0, a_max * a_max - a_rad * a_rad)));
      const Eigen::Vector3d f_b = m * (a_rad * head + a_tan * lat + (a_z + g) * up);
      // the heading to the centre turns at −v_t / r about world up
      std::tie(thrust, rate) = track_force(f_b, head, (-v_t / r) * up);
      break;
    }
    case Task::flip: {
      const double w = d.scalar;
      if (w == 0.0) {  // loop complete (the tracker shows 0): recover as hover
        std::tie(thrust, rate) = track_force(hover_force(d.p, d.v), head, Eigen::Vector3d::Zero());
        break;
      }
      // thrust only while the thrust axis points up, at m g π: a turn at constant rate
      // then keeps the altitude periodic (the up half reverses the vertical velocity
      // that the ballistic down half builds, for any rate), plus an altitude correction
      rate = Eigen::Vector3d(k_.k_align_1_s * lat.z(), -w, -k_.k_align_1_s * lat.x());
      const double c = up_ahead(rate).z();
      double a = 0.0;
      if (c > 0) a = k_.flip_boost * g * kPi + k_.flip_kp_1_s2 * d.p.dot(up) + k_.flip_kd_1_s * d.v.dot(up);
      thrust = std::clamp(m * a, 0.0, f_max);
      break;
    }
    case Task::roll: {
      const double n = d.scalar;
      if (std::abs(kTwoPi * n) < k_.roll_handover_rad) {
        std::tie(thrust, rate) =
            track_force(hover_force(d.p, d.v), head, Eigen::Vector3d::Zero());
        break;
      }
      const double w_roll =
          std::min(task_.roll_rate_rad_s, task_.roll_brake_1_s * kTwoPi * std::abs(n));
      rate = Eigen::Vector3d(n > 0 ? w_roll : -w_roll, -k_.k_align_1_s * head.z(),
                             k_.k_align_1_s * head.y());
      const double c = up_ahead(rate).z();
      if (c > k_.roll_min_cos) {
        const double a_z = k_.kp_z_1_s2 * d.p.dot(up) + k_.kd_z_1_s * d.v.dot(up);
        thrust = std::clamp(m * (g + a_z) / c, 0.0, f_max);
      } else {
        thrust = k_.roll_idle_frac * f_max;
      }
      break;
    }
  }
  return normalized_action(thrust, rate, nominal_).cwiseMax(-1.0).cwiseMin(1.0);
}

}  // namespace gear::harness
