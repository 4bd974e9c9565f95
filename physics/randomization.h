// Per-episode domain randomisation, scaled by a level (the curriculum's in [0, 1]; scenarios
// up to kMaxRandomizationLevel), and fixed multiplicative shifts of an airframe.
#pragma once
#include "physics/quad_params.h"
#include "physics/rng.h"

namespace gear::physics {

// relative half-widths at level 1 (0.1 = ±10 %)
struct DomainRandomization {
  double mass = 0.1;
  double inertia = 0.1;           // each axis independently
  double motor_f_max = 0.1;
  double motor_tau = 0.1;
  double drag = 0.1;              // x-y share one factor (keeps isotropy), z its own
};

constexpr double kMaxRandomizationLevel = 3.0;
// level·w must not exceed this: every factor 1 + level·U[-w, w] stays ≥ 0.1
constexpr double kMaxRandomizationSpread = 0.9;

// a copy of nominal with every randomised field scaled by (1 + level·U[-w, w]);
// level in [0, kMaxRandomizationLevel], every level·w ≤ kMaxRandomizationSpread
QuadParams randomize(const QuadParams& nominal, const DomainRandomization& dr, double level,
                     Rng& rng);

// multiplicative shifts of the nominal airframe (1 = unchanged), applied before
// randomisation: "this drone, 25 % heavier, motors twice as slow"
struct AirframeScale {
  double mass = 1;
  double inertia = 1;      // all three axes
  double motor_f_max = 1;
  double motor_tau = 1;
  double drag = 1;         // all three axes
  bool identity() const {
    return mass == 1 && inertia == 1 && motor_f_max == 1 && motor_tau == 1 && drag == 1;
  }
};
QuadParams scaled(const QuadParams& nominal, const AirframeScale& scale);

// thrust-to-weight ratio 4 f_max / (m g)
double thrust_to_weight(const QuadParams& p);

}  // namespace gear::physics
