// Per-episode domain randomisation, scaled by the curriculum level in [0, 1].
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

// a copy of nominal with every randomised field scaled by (1 + level·U[-w, w])
QuadParams randomize(const QuadParams& nominal, const DomainRandomization& dr, double level,
                     Rng& rng);

}  // namespace gear::physics
