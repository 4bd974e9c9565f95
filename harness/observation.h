// Observation layouts shared by the tasks, the networks and the trainer.
// Actor (27): s_rel (18) + previous action (4) + cmd (5). R_rel is flattened column by
// column so that the x-y part of each column is an adjacent ρ₁ pair (SPEC §5).
#pragma once

namespace gear::harness::obs {

inline constexpr int kPRel = 0;      // p_rel = Rᵀ(p_des − p), 3
inline constexpr int kVRel = 3;      // v_rel = Rᵀ(v_des − v), 3
inline constexpr int kOmegaRel = 6;  // ω_rel = ω_des_b − ω_b, 3
inline constexpr int kRRel = 9;      // R_rel = Rᵀ R_z(ψ_des), 9, column-major
inline constexpr int kPrevAction = 18;  // previous normalised action [-1, 1]^4
inline constexpr int kCmd = 22;         // one-hot task (4) + scalar (1)
inline constexpr int kCmdScalar = 26;
inline constexpr int kActorDim = 27;

// Critic: the clean actor observation, then privileged terms
inline constexpr int kMotorThrust = 27;  // motor thrusts / motor f_max, 4
inline constexpr int kParams = 31;       // mass, Jxx, Jyy, Jzz, f_max, tau, drag_xy, drag_z
                                         // as ratios to nominal minus 1, 8
inline constexpr int kCriticDim = 39;

inline constexpr int kActionDim = 4;  // [f_sum, ω_x, ω_y, ω_z], normalised to [-1, 1]

}  // namespace gear::harness::obs
