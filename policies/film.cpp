// FiLM generator and modulation (see film.h).
#include "policies/film.h"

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

// cu ← the distinct columns of c (bitwise), in order of first appearance; col[j] ← the
// index in cu of column j
template <class T>
void distinct_columns(const CRef<T>& c, Mat<T>& cu, std::vector<int>& col) {
  const Eigen::Index rows = c.rows(), cols = c.cols();
  const size_t bytes = static_cast<size_t>(rows) * sizeof(T);
  const auto column = [&](Eigen::Index j) {
    return reinterpret_cast<const char*>(c.data() + j * c.outerStride());
  };
  // open addressing over first-appearance indices; -1 is empty
  size_t slots = 16;
  while (slots < 2 * static_cast<size_t>(cols)) slots *= 2;
  std::vector<int> table(slots, -1);
  std::vector<Eigen::Index> first;  // the column of c each distinct column was copied from
  col.resize(static_cast<size_t>(cols));
  for (Eigen::Index j = 0; j < cols; ++j) {
    const char* p = column(j);
    uint64_t h = 1469598103934665603ull;  // FNV-1a
    for (size_t k = 0; k < bytes; ++k) h = (h ^ static_cast<unsigned char>(p[k])) * 1099511628211ull;
    size_t s = static_cast<size_t>(h) & (slots - 1);
    while (table[s] >= 0 && std::memcmp(column(first[static_cast<size_t>(table[s])]), p, bytes) != 0)
      s = (s + 1) & (slots - 1);
    if (table[s] < 0) {
      table[s] = static_cast<int>(first.size());
      first.push_back(j);
    }
    col[static_cast<size_t>(j)] = table[s];
  }
  cu.resize(rows, static_cast<Eigen::Index>(first.size()));
  for (size_t u = 0; u < first.size(); ++u) cu.col(static_cast<Eigen::Index>(u)) = c.col(first[u]);
}

}  // namespace

template <class T>
void FilmGenerator<T>::forward(const T* theta, const CRef<T>& c, Cache& cache) const {
  distinct_columns<T>(c, cache.cu, cache.col);
  // padded with copies of the first to a whole number of Eigen's register-block columns
  // (nr): Eigen multiplies a one-column right-hand side as a matrix-vector product and
  // the last columns of a ragged one in another kernel, whose sums round differently, and
  // a column's output must not depend on the rest of its batch (evaluation results do not
  // depend on threads or ranks). The copies get no gradient.
  constexpr Eigen::Index nr = Eigen::internal::gebp_traits<T, T>::nr;
  cache.distinct = cache.cu.cols();
  const Eigen::Index padded = (cache.distinct + nr - 1) / nr * nr;
  if (padded != cache.distinct) {
    cache.cu.conservativeResize(Eigen::NoChange, padded);
    for (Eigen::Index u = cache.distinct; u < padded; ++u) cache.cu.col(u) = cache.cu.col(0);
  }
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
  cache.dgu.setZero(out_dim, cache.cu.cols());
  for (Eigen::Index j = 0; j < c.cols(); ++j) cache.dgu.col(cache.col[static_cast<size_t>(j)]) += dg.col(j);
  l2.backward(theta, cache.h, cache.dgu, grad, &cache.dh);
  tanh_backward<T>(cache.h, cache.dh);
  l1.backward(theta, cache.cu, cache.dh, grad, nullptr);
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
