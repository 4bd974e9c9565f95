// FiLM generator and modulation (see film.h).
#include "policies/film.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>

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

namespace {

// The distinct columns are padded with copies of the first to a multiple of P columns, at
// least 20: Eigen multiplies a one-column right-hand side as a matrix-vector product, a
// small one coefficient by coefficient, the last columns of a ragged one in another kernel,
// and the scalar tail of an elementwise loop outside its vector code, and each rounds
// differently. With a whole number of register blocks (nr) and of packets, and more than
// Eigen's 20-sum threshold for the small-product path, a column's output does not depend
// on the rest of its batch (evaluation results do not depend on threads or ranks).
template <class T>
constexpr Eigen::Index kPad = std::max<Eigen::Index>(Eigen::internal::gebp_traits<T, T>::nr,
                                                     Eigen::internal::packet_traits<T>::size);

// cache.cu ← the distinct columns of c (bitwise), in order of first appearance, padded;
// cache.col[j] ← the index in cu of column j; cache.distinct ← their number
template <class T>
void distinct_columns(const CRef<T>& c, typename FilmGenerator<T>::Cache& cache) {
  const Eigen::Index rows = c.rows(), cols = c.cols();
  const size_t bytes = static_cast<size_t>(rows) * sizeof(T);
  const auto column = [&](Eigen::Index j) {
    return reinterpret_cast<const char*>(c.data() + j * c.outerStride());
  };
  // open addressing over first-appearance indices, at most half full; -1 is empty
  size_t slots = 16;
  while (slots < 2 * static_cast<size_t>(cols)) slots *= 2;
  cache.table.assign(slots, -1);
  cache.first.clear();
  cache.col.resize(static_cast<size_t>(cols));
  for (Eigen::Index j = 0; j < cols; ++j) {
    const char* p = column(j);
    uint64_t h = 1469598103934665603ull;  // FNV-1a
    for (size_t k = 0; k < bytes; ++k) h = (h ^ static_cast<unsigned char>(p[k])) * 1099511628211ull;
    size_t s = static_cast<size_t>(h) & (slots - 1);
    while (cache.table[s] >= 0 &&
           std::memcmp(column(cache.first[static_cast<size_t>(cache.table[s])]), p, bytes) != 0)
      s = (s + 1) & (slots - 1);
    if (cache.table[s] < 0) {
      cache.table[s] = static_cast<int>(cache.first.size());
      cache.first.push_back(j);
    }
    cache.col[static_cast<size_t>(j)] = cache.table[s];
  }
  constexpr Eigen::Index P = kPad<T>;
  cache.distinct = static_cast<Eigen::Index>(cache.first.size());
  constexpr Eigen::Index least = (EIGEN_GEMM_TO_COEFFBASED_THRESHOLD + P - 1) / P * P;
  const Eigen::Index padded = cols == 0 ? 0 : std::max(least, (cache.distinct + P - 1) / P * P);
  cache.cu.resize(rows, padded);
  for (Eigen::Index u = 0; u < padded; ++u)
    cache.cu.col(u) = c.col(cache.first[static_cast<size_t>(u < cache.distinct ? u : 0)]);
}

}  // namespace

template <class T>
void FilmGenerator<T>::forward(const T* theta, const CRef<T>& c, Cache& cache) const {
  distinct_columns<T>(c, cache);
  l1.forward(theta, cache.cu, cache.h);
  tanh_forward<T>(cache.h, cache.h);
  l2.forward(theta, cache.h, cache.gu);
  cache.g.resize(out_dim, c.cols());
  for (Eigen::Index j = 0; j < c.cols(); ++j) cache.g.col(j) = cache.gu.col(cache.col[static_cast<size_t>(j)]);
}

template <class T>
void FilmGenerator<T>::backward(const T* theta, const CRef<T>& c, const CRef<T>& dg,
                                Cache& cache, T* grad, Mat<T>* dc) const {
  if (dg.rows() != out_dim || dg.cols() != c.cols() ||
      cache.col.size() != static_cast<size_t>(c.cols()))
    throw std::invalid_argument("FilmGenerator::backward: gradient shape mismatch");
  if (dc) {  // dL/dc is per column: the hidden layer spread back out to every column
    cache.hc.resize(hidden, c.cols());
    for (Eigen::Index j = 0; j < c.cols(); ++j) cache.hc.col(j) = cache.h.col(cache.col[static_cast<size_t>(j)]);
    l2.backward(theta, cache.hc, dg, grad, &cache.dh);
    tanh_backward<T>(cache.hc, cache.dh);
    l1.backward(theta, c, cache.dh, grad, dc);
    return;
  }
  // the padding has no gradient: the backward pass runs on the distinct columns alone
  const Eigen::Index U = cache.distinct;
  cache.dgu.setZero(out_dim, U);
  for (Eigen::Index j = 0; j < c.cols(); ++j) cache.dgu.col(cache.col[static_cast<size_t>(j)]) += dg.col(j);
  const auto h = cache.h.leftCols(U);
  l2.backward(theta, h, cache.dgu, grad, &cache.dh);
  tanh_backward<T>(h, cache.dh);
  l1.backward(theta, cache.cu.leftCols(U), cache.dh, grad, nullptr);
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
