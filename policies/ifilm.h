// IFiLM (EquAct's invariant FiLM): modulation that keeps SO(2) equivariance. Trivial (ρ₀)
// channels get a scale and a shift; each ρ₁ field gets ONE scale applied to both of its
// components and no shift (a shift would pick a direction; separate x/y scales would
// distort the circle). Since γ and β come from the command, which is invariant, the
// modulated layer commutes with rotations.
#pragma once
#include "policies/film.h"

namespace gear::policies {

// ρ₁ features of n fields are stored [x_1..x_n; y_1..y_n] (2n × B)
// u = u_pre ⊙ (1 + dg0) + b0 (ρ₀, m × B); v = v_pre ⊙ [1 + dg1; 1 + dg1] (ρ₁, 2n × B)
template <class T>
void ifilm_forward(const CRef<T>& u_pre, const CRef<T>& v_pre, const CRef<T>& dg0,
                   const CRef<T>& b0, const CRef<T>& dg1, MRef<T> u, MRef<T> v);
// given du, dv: writes dL/d(dg0, b0, dg1) and dL/du_pre, dL/dv_pre
template <class T>
void ifilm_backward(const CRef<T>& u_pre, const CRef<T>& v_pre, const CRef<T>& dg0,
                    const CRef<T>& dg1, const CRef<T>& du, const CRef<T>& dv, MRef<T> d_dg0,
                    MRef<T> d_b0, MRef<T> d_dg1, MRef<T> du_pre, MRef<T> dv_pre);

}  // namespace gear::policies
