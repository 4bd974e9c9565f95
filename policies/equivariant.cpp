// SO(2)-equivariant linear map and gated-norm block (see equivariant.h).
#include "policies/equivariant.h"

#include <cmath>
#include <stdexcept>

namespace gear::policies {

template <class T>
EquiLinear<T>::EquiLinear(ParamLayout& layout, const std::string& name, int in_fields,
                          int out_fields)
    : in(in_fields), out(out_fields) {
  if (in_fields <= 0 || out_fields <= 0)
    throw std::invalid_argument("EquiLinear '" + name + "': field counts must be positive");
  a = layout.add(name + ".a", out, in);
  b = layout.add(name + ".b", out, in);
}

template <class T>
void EquiLinear<T>::init(T* theta, Rng& rng, double gain) const {
  const double sd = gain / std::sqrt(2.0 * in);
  for (int i = 0; i < out * in; ++i) theta[a + i] = static_cast<T>(sd * rng.normal());
  for (int i = 0; i < out * in; ++i) theta[b + i] = static_cast<T>(sd * rng.normal());
}

template <class T>
void EquiLinear<T>::forward(const T* theta, const CRef<T>& z, Cache& cache, Mat<T>& v) const {
  if (z.rows() != 2 * in)
    throw std::invalid_argument("EquiLinear::forward: input has " + std::to_string(z.rows()) +
                                " rows, expected " + std::to_string(2 * in));
  CMatMap<T> A(theta + a, out, in), B(theta + b, out, in);
  // one GEMM on the real form is as many flops as four small ones and faster
  cache.W.resize(2 * out, 2 * in);
  cache.W.topLeftCorner(out, in) = A;
  cache.W.topRightCorner(out, in) = -B;
  cache.W.bottomLeftCorner(out, in) = B;
  cache.W.bottomRightCorner(out, in) = A;
  v.resize(2 * out, z.cols());
  v.noalias() = cache.W * z;
}

template <class T>
void EquiLinear<T>::backward(const T* theta, const CRef<T>& z, const CRef<T>& dv, Cache& cache,
                             T* grad, Mat<T>* dz) const {
  cache.dW.resize(2 * out, 2 * in);
  cache.dW.noalias() = dv * z.transpose();
  MatMap<T> dA(grad + a, out, in), dB(grad + b, out, in);
  dA += cache.dW.topLeftCorner(out, in) + cache.dW.bottomRightCorner(out, in);
  dB += cache.dW.bottomLeftCorner(out, in) - cache.dW.topRightCorner(out, in);
  if (dz) {
    dz->resize(2 * in, z.cols());
    dz->noalias() = cache.W.transpose() * dv;
  }
}

template <class T>
int EquiLinear<T>::trace(const T* theta, Graph& g, int z) const {
  CMatMap<T> A(theta + a, out, in), B(theta + b, out, in);
  Eigen::MatrixXf W(2 * out, 2 * in);
  W << A.template cast<float>(), -B.template cast<float>(), B.template cast<float>(),
      A.template cast<float>();
  return g.dense(z, std::move(W), Eigen::VectorXf::Zero(2 * out));
}

template <class T>
EquiBlock<T>::EquiBlock(ParamLayout& layout, const std::string& name, int scalars_in,
                        int fields_in, int scalars, int fields)
    : s_in(scalars_in),
      z_in(fields_in),
      n0(scalars),
      n1(fields),
      lin0(layout, name + ".lin0", scalars_in, scalars + fields),
      lin1(layout, name + ".lin1", fields_in, fields) {}

template <class T>
void EquiBlock<T>::init(T* theta, Rng& rng) const {
  lin0.init(theta, rng, 1.0);
  lin1.init(theta, rng, 1.0);
}

template <class T>
void EquiBlock<T>::forward(const T* theta, const CRef<T>& s, const CRef<T>& z, Cache& c,
                           const Mat<T>* mod, int mod_row) const {
  const Eigen::Index B = s.cols();
  const int m = n0 + n1;
  lin0.forward(theta, s, c.u_pre);
  lin1.forward(theta, z, c.l1, c.v_pre);
  const Mat<T>* u = &c.u_pre;
  const Mat<T>* v = &c.v_pre;
  if (mod) {
    c.u.resize(m, B);
    c.v.resize(2 * n1, B);
    ifilm_forward<T>(c.u_pre, c.v_pre, mod->middleRows(mod_row, m),
                     mod->middleRows(mod_row + m, m), mod->middleRows(mod_row + 2 * m, n1), c.u,
                     c.v);
    u = &c.u;
    v = &c.v;
  }
  const T eps = T(kNormEps);
  c.s_out.resize(m, B);
  c.z_out.resize(2 * n1, B);
  auto ua = u->topRows(n0).array();
  // ELU, written as in layers.cpp
  c.s_out.topRows(n0).array() = T(0.5) * (ua + ua.abs()) + ((T(0.5) * (ua - ua.abs())).exp() - T(1));
  c.nrm.resize(n1, B);
  c.nrm.array() = (v->topRows(n1).array().square() + v->bottomRows(n1).array().square() +
                   eps * eps)
                      .sqrt();
  c.s_out.bottomRows(n1).array() = c.nrm.array() - eps;
  c.g.resize(n1, B);
  c.g.array() = T(1) / (T(1) + (-u->bottomRows(n1).array()).exp());
  c.z_out.topRows(n1).array() = v->topRows(n1).array() * c.g.array();
  c.z_out.bottomRows(n1).array() = v->bottomRows(n1).array() * c.g.array();
}

template <class T>
void EquiBlock<T>::backward(const T* theta, const CRef<T>& s, const CRef<T>& z, Mat<T>& ds_out,
                            Mat<T>& dz_out, Cache& c, T* grad, Mat<T>* ds, Mat<T>* dz,
                            const Mat<T>* mod, Mat<T>* dmod, int mod_row) const {
  const Eigen::Index B = s.cols();
  const int m = n0 + n1;
  const Mat<T>& v = mod ? c.v : c.v_pre;
  auto vx = v.topRows(n1).array();
  auto vy = v.bottomRows(n1).array();
  // through the gates: z' = v σ(g)
  c.dg.resize(n1, B);
  c.dg.array() = (dz_out.topRows(n1).array() * vx + dz_out.bottomRows(n1).array() * vy) *
                 c.g.array() * (T(1) - c.g.array());
  c.dv.resize(2 * n1, B);
  // through the norms: d‖v‖/dv = v / sqrt(|v|² + ε²)
  const auto dn = ds_out.bottomRows(n1).array() / c.nrm.array();
  c.dv.topRows(n1).array() = dz_out.topRows(n1).array() * c.g.array() + dn * vx;
  c.dv.bottomRows(n1).array() = dz_out.bottomRows(n1).array() * c.g.array() + dn * vy;
  c.du.resize(m, B);
  // ELU' from its output: min(y, 0) + 1
  auto e = c.s_out.topRows(n0).array();
  c.du.topRows(n0).array() = ds_out.topRows(n0).array() * (T(0.5) * (e - e.abs()) + T(1));
  c.du.bottomRows(n1) = c.dg;
  if (mod) {
    // ds_out / dz_out are free now: reuse them for the pre-IFiLM gradients
    ds_out.resize(m, B);
    dz_out.resize(2 * n1, B);
    ifilm_backward<T>(c.u_pre, c.v_pre, mod->middleRows(mod_row, m), mod->middleRows(mod_row + 2 * m, n1),
                      c.du, c.dv, dmod->middleRows(mod_row, m), dmod->middleRows(mod_row + m, m),
                      dmod->middleRows(mod_row + 2 * m, n1), ds_out, dz_out);
    lin0.backward(theta, s, ds_out, grad, ds);
    lin1.backward(theta, z, dz_out, c.l1, grad, dz);
  } else {
    lin0.backward(theta, s, c.du, grad, ds);
    lin1.backward(theta, z, c.dv, c.l1, grad, dz);
  }
}

template <class T>
void EquiBlock<T>::trace(const T* theta, Graph& g, int s, int z, int mod, int mod_row,
                         int& s_out, int& z_out) const {
  const int m = n0 + n1;
  int u = lin0.trace(theta, g, s);
  int v = lin1.trace(theta, g, z);
  // the field index of each of v's 2 n1 rows ([x_1..x_n; y_1..y_n])
  std::vector<int> field(static_cast<size_t>(2 * n1));
  for (int k = 0; k < 2 * n1; ++k) field[static_cast<size_t>(k)] = k % n1;
  if (mod >= 0) {
    u = trace_film(g, u, mod, mod_row, m);
    std::vector<int> rows1(field);
    for (int& r : rows1) r += mod_row + 2 * m;
    v = g.mul(v, g.affine(g.gather(mod, rows1), 1.0f, 1.0f));
  }
  const float eps = static_cast<float>(kNormEps);
  const int vx = g.rows(v, 0, n1), vy = g.rows(v, n1, n1);
  const int sq = g.add(g.mul(vx, vx), g.mul(vy, vy));
  const int nrm = g.affine(g.unary(GraphOp::sqrt, g.affine(sq, eps * eps, 1.0f)), -eps, 1.0f);
  s_out = g.concat({g.unary(GraphOp::elu, g.rows(u, 0, n0)), nrm});
  const int gate = g.unary(GraphOp::sigmoid, g.rows(u, n0, n1));
  z_out = g.mul(v, g.gather(gate, field));
}

template <class T>
void rotate_pairs(Mat<T>& x, const std::vector<PairRows>& pairs, const Vec<T>& angle) {
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    const T c = std::cos(angle(j)), s = std::sin(angle(j));
    for (const auto& p : pairs) {
      const T px = x(p.x, j), py = x(p.y, j);
      x(p.x, j) = c * px - s * py;
      x(p.y, j) = s * px + c * py;
    }
  }
}

#define GEAR_INSTANTIATE(T)       \
  template struct EquiLinear<T>;  \
  template struct EquiBlock<T>;   \
  template void rotate_pairs<T>(Mat<T>&, const std::vector<PairRows>&, const Vec<T>&);
GEAR_INSTANTIATE(float)
GEAR_INSTANTIATE(double)
#undef GEAR_INSTANTIATE

}  // namespace gear::policies
