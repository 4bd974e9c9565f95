// What acts on one drone besides its own airframe (scenario keys "wind" and "latency"):
// a world-frame wind (constant mean plus gusts) entering the drag through the air-relative
// velocity, and delays on the action and on the state the policy observes. All of it is
// per episode; the gust noise comes from the episode's own RNG stream, advanced once per
// physics substep, so results do not depend on the thread count.
//
// Gust models (each axis zero-mean with standard deviation sigma):
//  - ou: an Ornstein–Uhlenbeck process per world axis with correlation time tau:
//    R(t) = sigma² exp(-|t|/tau). Discretised exactly (x' = a x + sigma sqrt(1 - a²) n,
//    a = exp(-dt/tau)).
//  - dryden: the Dryden spectra (MIL-F-8785C form) with one intensity sigma
//    and one length scale L for all three axes, frozen turbulence carried at airspeed
//    V = max(|mean wind|, 1 m/s), T = L/V. Longitudinal (along the mean wind's horizontal
//    direction, world x when there is none): first order, R_u(t) = sigma² exp(-|t|/T).
//    Lateral and vertical: H(s) ∝ (1 + √3 T s)/(1 + T s)², R(t) = sigma² (1 - |t|/(2T))
//    exp(-|t|/T); realised as √3 x1 + (1 - √3) x2 with x1 a unit OU process and x2 its
//    first-order lag (both exponential-integrator steps), scaled so that the discrete
//    stationary variance is exactly sigma².
#pragma once
#include <Eigen/Core>
#include <cstdint>

#include "physics/rng.h"

namespace gear::physics {

enum class GustModel { none, ou, dryden };

struct WindSpec {
  Eigen::Vector3d mean_w = Eigen::Vector3d::Zero();  // constant wind, world frame (m/s)
  GustModel gusts = GustModel::none;
  double sigma_m_s = 0;     // gust intensity per axis
  double tau_s = 1;         // ou: correlation time
  double length_m = 1;      // dryden: turbulence length scale
  std::uint64_t seed = 0;   // the gust noise stream (drawn from the episode's RNG)
  bool active() const { return gusts != GustModel::none || !mean_w.isZero(); }
};

struct Disturbance {
  WindSpec wind;
  int action_delay_substeps = 0;       // an action takes effect this many substeps late
  int observation_delay_substeps = 0;  // the policy sees the state this many substeps old
};

// largest delay the simulator keeps history for (substeps)
constexpr int kMaxDelaySubsteps = 200;

// the gust velocity of one drone, advanced one physics substep at a time
class GustProcess {
 public:
  GustProcess() = default;
  GustProcess(const WindSpec& wind, double dt_s);
  // advances by dt and returns the gust velocity (world frame) over the coming substep
  Eigen::Vector3d step();
  // the wind over the coming substep: mean + gust
  Eigen::Vector3d wind_step() { return mean_ + step(); }

 private:
  GustModel model_ = GustModel::none;
  Eigen::Vector3d mean_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d frame_ = Eigen::Matrix3d::Identity();  // columns: u, v, w axes in world
  double a_ = 0, b_ = 0;   // x' = a x + b n (unit-variance first stage)
  double c_ = 0;           // dryden lateral/vertical output scale
  double sigma_ = 0;
  Eigen::Vector3d x1_ = Eigen::Vector3d::Zero(), x2_ = Eigen::Vector3d::Zero();
  Rng rng_;
  // standard normals by Marsaglia's polar method, two per draw (one kept): a third of
  // Box–Muller's transcendental calls, on the hot path of every substep
  double normal();
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace gear::physics
