// IFiLM modulation (see ifilm.h).
#include "policies/ifilm.h"

namespace gear::policies {

template <class T>
void ifilm_forward(const CRef<T>& u_pre, const CRef<T>& v_pre, const CRef<T>& dg0,
                   const CRef<T>& b0, const CRef<T>& dg1, MRef<T> u, MRef<T> v) {
  const Eigen::Index n = dg1.rows();
  u.array() = u_pre.array() * (T(1) + dg0.array()) + b0.array();
  v.topRows(n).array() = v_pre.topRows(n).array() * (T(1) + dg1.array());
  v.bottomRows(n).array() = v_pre.bottomRows(n).array() * (T(1) + dg1.array());
}

template <class T>
void ifilm_backward(const CRef<T>& u_pre, const CRef<T>& v_pre, const CRef<T>& dg0,
                    const CRef<T>& dg1, const CRef<T>& du, const CRef<T>& dv, MRef<T> d_dg0,
                    MRef<T> d_b0, MRef<T> d_dg1, MRef<T> du_pre, MRef<T> dv_pre) {
  const Eigen::Index n = dg1.rows();
  d_dg0.array() = du.array() * u_pre.array();
  d_b0 = du;
  d_dg1.array() = dv.topRows(n).array() * v_pre.topRows(n).array() +
                  dv.bottomRows(n).array() * v_pre.bottomRows(n).array();
  du_pre.array() = du.array() * (T(1) + dg0.array());
  dv_pre.topRows(n).array() = dv.topRows(n).array() * (T(1) + dg1.array());
  dv_pre.bottomRows(n).array() = dv.bottomRows(n).array() * (T(1) + dg1.array());
}

#define GEAR_INSTANTIATE(T)                                                                \
  template void ifilm_forward<T>(const CRef<T>&, const CRef<T>&, const CRef<T>&,           \
                                 const CRef<T>&, const CRef<T>&, MRef<T>, MRef<T>);        \
  template void ifilm_backward<T>(const CRef<T>&, const CRef<T>&, const CRef<T>&,          \
                                  const CRef<T>&, const CRef<T>&, const CRef<T>&, MRef<T>, \
                                  MRef<T>, MRef<T>, MRef<T>, MRef<T>);
GEAR_INSTANTIATE(float)
GEAR_INSTANTIATE(double)
#undef GEAR_INSTANTIATE

}  // namespace gear::policies
