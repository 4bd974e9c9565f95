// Per-episode domain randomisation of the airframe (mass, inertia, motors, drag).
#include "physics/randomization.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gear::physics {

namespace {
void check_width(const char* field, double w, double level) {
  if (!std::isfinite(w) || w < 0.0 || w * level > kMaxRandomizationSpread)
    throw std::invalid_argument(std::string("domain randomization: ") + field + " = " +
                                std::to_string(w) + " at level " + std::to_string(level) +
                                " (expected w >= 0 and level * w <= " +
                                std::to_string(kMaxRandomizationSpread) + ")");
}
}  // namespace

QuadParams randomize(const QuadParams& nominal, const DomainRandomization& dr, double level,
                     Rng& rng) {
  if (!std::isfinite(level) || level < 0.0 || level > kMaxRandomizationLevel)
    throw std::invalid_argument("domain randomization: level = " + std::to_string(level) +
                                " (expected in [0, " + std::to_string(kMaxRandomizationLevel) + "])");
  check_width("mass", dr.mass, level);
  check_width("inertia", dr.inertia, level);
  check_width("motor_f_max", dr.motor_f_max, level);
  check_width("motor_tau", dr.motor_tau, level);
  check_width("drag", dr.drag, level);

  // draw order is fixed (part of the seed contract): mass, J x y z, f_max, tau, drag xy, z
  auto factor = [&](double w) { return 1.0 + level * rng.symmetric(w); };
  QuadParams p = nominal;
  Dynamics& d = p.dynamics;
  d.mass_kg *= factor(dr.mass);
  for (int k = 0; k < 3; ++k) d.inertia_kgm2[k] *= factor(dr.inertia);
  d.motor_f_max_n *= factor(dr.motor_f_max);
  d.motor_tau_s *= factor(dr.motor_tau);
  const double drag_xy = factor(dr.drag);  // one factor keeps x-y drag isotropic
  d.drag_n_s_per_m.x() *= drag_xy;
  d.drag_n_s_per_m.y() *= drag_xy;
  d.drag_n_s_per_m.z() *= factor(dr.drag);
  // ±10 % per axis can break the triangle inequality of a flat frame: pull J_max back onto it
  for (int k = 0; k < 3; ++k) {
    const double others = d.inertia_kgm2[(k + 1) % 3] + d.inertia_kgm2[(k + 2) % 3];
    if (d.inertia_kgm2[k] > others) d.inertia_kgm2[k] = others;
  }
  return p;
}

QuadParams scaled(const QuadParams& nominal, const AirframeScale& s) {
  for (double f : {s.mass, s.inertia, s.motor_f_max, s.motor_tau, s.drag})
    if (!std::isfinite(f) || f <= 0)
      throw std::invalid_argument("airframe scale: factor " + std::to_string(f) + " (expected > 0)");
  QuadParams p = nominal;
  Dynamics& d = p.dynamics;
  d.mass_kg *= s.mass;
  d.inertia_kgm2 *= s.inertia;
  d.motor_f_max_n *= s.motor_f_max;
  d.motor_tau_s *= s.motor_tau;
  d.drag_n_s_per_m *= s.drag;
  return p;
}

double thrust_to_weight(const QuadParams& p) {
  return p.f_max_total_n() / (p.dynamics.mass_kg * p.dynamics.gravity_m_s2);
}

}  // namespace gear::physics
