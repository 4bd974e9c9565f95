// Per-episode domain randomisation of the airframe (mass, inertia, motors, drag).
#include "physics/randomization.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gear::physics {

namespace {
void check_width(const char* field, double w) {
  if (!std::isfinite(w) || w < 0.0 || w >= 1.0)
    throw std::invalid_argument(std::string("domain randomization: ") + field + " = " +
                                std::to_string(w) + " (expected in [0, 1))");
}
}  // namespace

QuadParams randomize(const QuadParams& nominal, const DomainRandomization& dr, double level,
                     Rng& rng) {
  if (!std::isfinite(level) || level < 0.0 || level > 1.0)
    throw std::invalid_argument("domain randomization: level = " + std::to_string(level) +
                                " (expected in [0, 1])");
  check_width("mass", dr.mass);
  check_width("inertia", dr.inertia);
  check_width("motor_f_max", dr.motor_f_max);
  check_width("motor_tau", dr.motor_tau);
  check_width("drag", dr.drag);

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

}  // namespace gear::physics
