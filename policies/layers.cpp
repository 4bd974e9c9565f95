// Dense layer and pointwise activations (see layers.h).
#include "policies/layers.h"

#include <cmath>
#include <stdexcept>

namespace gear::policies {

template <class T>
Dense<T>::Dense(ParamLayout& layout, const std::string& name, int in_dim, int out_dim)
    : in(in_dim), out(out_dim) {
  if (in_dim <= 0 || out_dim <= 0)
    throw std::invalid_argument("Dense '" + name + "': sizes must be positive, got " +
                                std::to_string(in_dim) + " -> " + std::to_string(out_dim));
  w = layout.add(name + ".w", out, in);
  b = layout.add(name + ".b", out, 1);
}

template <class T>
void Dense<T>::init(T* theta, Rng& rng, double gain) const {
  const double sd = gain / std::sqrt(static_cast<double>(in));
  for (int i = 0; i < out * in; ++i) theta[w + i] = static_cast<T>(gain == 0 ? 0 : sd * rng.normal());
  for (int i = 0; i < out; ++i) theta[b + i] = T(0);
}

template <class T>
void Dense<T>::forward(const T* theta, const CRef<T>& x, Mat<T>& y) const {
  if (x.rows() != in)
    throw std::invalid_argument("Dense::forward: input has " + std::to_string(x.rows()) +
                                " rows, expected " + std::to_string(in));
  CMatMap<T> W(theta + w, out, in);
  Eigen::Map<const Vec<T>> bias(theta + b, out);
  y.resize(out, x.cols());
  // bias first, then accumulate: one pass less than "= W x" (which zero-fills) + bias
  y.colwise() = bias;
  y.noalias() += W * x;
}

template <class T>
void Dense<T>::backward(const T* theta, const CRef<T>& x, const CRef<T>& dy, T* grad,
                        Mat<T>* dx) const {
  if (dy.rows() != out || dy.cols() != x.cols())
    throw std::invalid_argument("Dense::backward: gradient shape mismatch");
  MatMap<T> dW(grad + w, out, in);
  Eigen::Map<Vec<T>> db(grad + b, out);
  dW.noalias() += dy * x.transpose();
  db += dy.rowwise().sum();
  if (dx) {
    CMatMap<T> W(theta + w, out, in);
    dx->resize(in, x.cols());
    dx->noalias() = W.transpose() * dy;
  }
}

template <class T>
int Dense<T>::trace(const T* theta, Graph& g, int a) const {
  return g.dense(a, CMatMap<T>(theta + w, out, in).template cast<float>(),
                 Eigen::Map<const Vec<T>>(theta + b, out).template cast<float>());
}

// Written with max(x, 0) = (x + |x|)/2 and min(x, 0) = (x − |x|)/2 (both exact in floating
// point) instead of select(): Eigen 3.4 does not vectorise select, which made the
// exponential a scalar libm call per element; abs also avoids the AVX-512 max intrinsic
// that trips GCC 12's false -Wmaybe-uninitialized.
template <class T>
void elu_forward(const CRef<T>& x, Mat<T>& y) {
  y.resize(x.rows(), x.cols());
  y.array() = T(0.5) * (x.array() + x.array().abs()) +
              ((T(0.5) * (x.array() - x.array().abs())).exp() - T(1));
}
template <class T>
void elu_backward(const CRef<T>& y, Mat<T>& d) {
  // ELU'(x) = 1 for x > 0, exp(x) = y + 1 otherwise: both are min(y, 0) + 1
  d.array() *= T(0.5) * (y.array() - y.array().abs()) + T(1);
}

template <class T>
void tanh_forward(const CRef<T>& x, Mat<T>& y) {
  y.resize(x.rows(), x.cols());
  y.array() = x.array().tanh();
}
template <class T>
void tanh_backward(const CRef<T>& y, Mat<T>& d) {
  d.array() *= T(1) - y.array().square();
}

template <class T>
void sigmoid_forward(const CRef<T>& x, Mat<T>& y) {
  y.resize(x.rows(), x.cols());
  y.array() = T(1) / (T(1) + (-x.array()).exp());
}
template <class T>
void sigmoid_backward(const CRef<T>& y, Mat<T>& d) {
  d.array() *= y.array() * (T(1) - y.array());
}

#define GEAR_INSTANTIATE(T)                                  \
  template struct Dense<T>;                                  \
  template void elu_forward<T>(const CRef<T>&, Mat<T>&);     \
  template void elu_backward<T>(const CRef<T>&, Mat<T>&);    \
  template void tanh_forward<T>(const CRef<T>&, Mat<T>&);    \
  template void tanh_backward<T>(const CRef<T>&, Mat<T>&);   \
  template void sigmoid_forward<T>(const CRef<T>&, Mat<T>&); \
  template void sigmoid_backward<T>(const CRef<T>&, Mat<T>&);
GEAR_INSTANTIATE(float)
GEAR_INSTANTIATE(double)
#undef GEAR_INSTANTIATE

}  // namespace gear::policies
