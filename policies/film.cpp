// FiLM generator and modulation (see film.h).
#include "policies/film.h"

namespace gear::policies {

template <class T>
FilmGenerator<T>::FilmGenerator(ParamLayout& layout, const std::string& name, int cond,
                                int hidden_dim, int out)
    : cond_dim(cond),
      hidden(hidden_dim),
      out_dim(out),
      l1(layout, name + ".l1", cond, hidden_dim),
      l2(layout, name + ".l2", hidden_dim, out) {}

template <class T>
void FilmGenerator<T>::init(T* theta, Rng& rng) const {
  l1.init(theta, rng, 1.0);
  l2.init(theta, rng, 0.0);
}

template <class T>
void FilmGenerator<T>::forward(const T* theta, const CRef<T>& c, Cache& cache) const {
  l1.forward(theta, c, cache.h);
  tanh_forward<T>(cache.h, cache.h);
  l2.forward(theta, cache.h, cache.g);
}

template <class T>
void FilmGenerator<T>::backward(const T* theta, const CRef<T>& c, const CRef<T>& dg,
                                Cache& cache, T* grad, Mat<T>* dc) const {
  l2.backward(theta, cache.h, dg, grad, &cache.dh);
  tanh_backward<T>(cache.h, cache.dh);
  l1.backward(theta, c, cache.dh, grad, dc);
}

template <class T>
int FilmGenerator<T>::trace(const T* theta, Graph& g, int c) const {
  return l2.trace(theta, g, g.unary(GraphOp::tanh, l1.trace(theta, g, c)));
}

int trace_film(Graph& g, int x, int gen, int first, int beta_shift) {
  const int n = g.size(x);
  const int gamma = g.affine(g.rows(gen, first, n), 1.0f, 1.0f);
  return g.add(g.mul(x, gamma), g.rows(gen, first + beta_shift, n));
}

template <class T>
void film_forward(const CRef<T>& x, const CRef<T>& dgamma, const CRef<T>& beta, MRef<T> y) {
  y.array() = x.array() * (T(1) + dgamma.array()) + beta.array();
}

template <class T>
void film_backward(const CRef<T>& x, const CRef<T>& dgamma, const CRef<T>& dy,
                   MRef<T> d_dgamma, MRef<T> d_beta, Mat<T>* dx) {
  d_dgamma.array() = dy.array() * x.array();
  d_beta = dy;
  if (dx) {
    dx->resize(x.rows(), x.cols());
    dx->array() = dy.array() * (T(1) + dgamma.array());
  }
}

#define GEAR_INSTANTIATE(T)                                                             \
  template struct FilmGenerator<T>;                                                     \
  template void film_forward<T>(const CRef<T>&, const CRef<T>&, const CRef<T>&, MRef<T>); \
  template void film_backward<T>(const CRef<T>&, const CRef<T>&, const CRef<T>&, MRef<T>, \
                                 MRef<T>, Mat<T>*);
GEAR_INSTANTIATE(float)
GEAR_INSTANTIATE(double)
#undef GEAR_INSTANTIATE

}  // namespace gear::policies
