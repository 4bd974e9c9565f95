// FiLM (feature-wise linear modulation): y = x ⊙ γ(c) + β(c) with γ = 1 + Δγ. The
// generator maps the command c through one tanh hidden layer to [Δγ; β] for every
// modulated feature; its output layer starts at zero, so a fresh FiLM is the identity and
// training starts from the unconditioned backbone.
//
// The generator sees the command rows only, and a batch repeats them: an env's command is
// fixed for its episode (Roll's changes once per turn), so a PPO minibatch holds each env
// several times, and every Hover column carries the same command. forward() therefore
// runs the generator once per distinct column (bitwise equal) and copies the result out;
// backward() sums the columns' gradients per distinct column first. That is the same
// per-column arithmetic, regrouped: a column's output does not depend on what else its
// batch holds, and the weight gradients differ from a per-column pass in the last bits.
#pragma once
#include <string>
#include <vector>

#include "policies/layers.h"

namespace gear::policies {

template <class T>
using MRef = Eigen::Ref<Mat<T>>;

template <class T>
struct FilmGenerator {
  int cond_dim = 0;
  int hidden = 0;
  int out_dim = 0;  // number of generated scalars per column (Δγ's and β's)
  Dense<T> l1, l2;

  struct Cache {
    std::vector<int> col;        // column j of c equals distinct column col[j]
    Eigen::Index distinct = 0;   // distinct columns of c
    Mat<T> cu;                   // them, in order of first appearance, then padding (film.cpp)
    Mat<T> h;                    // tanh hidden, per column of cu
    Mat<T> gu;                   // [Δγ; β] per column of cu
    Mat<T> g;                    // generated [Δγ; β] per column of c, out_dim × B
    Mat<T> dgu, dh, hc;          // backward scratch
    std::vector<int> table;      // forward scratch: the hash table of distinct columns
    std::vector<Eigen::Index> first;  // and the column of c each was first seen at
  };

  FilmGenerator() = default;
  FilmGenerator(ParamLayout& layout, const std::string& name, int cond, int hidden_dim,
                int out);
  // hidden layer N(0, 1/in); output layer zero (FiLM starts as identity)
  void init(T* theta, Rng& rng) const;
  void forward(const T* theta, const CRef<T>& c, Cache& cache) const;
  // dg: dL/d[Δγ; β] (out_dim × B); accumulates parameter gradients; writes dL/dc if asked
  // (that one is per column, so asking for it runs the generator's backward on every column)
  void backward(const T* theta, const CRef<T>& c, const CRef<T>& dg, Cache& cache, T* grad,
                Mat<T>* dc) const;
  // appends the generator on graph node c; returns the [Δγ; β] node
  int trace(const T* theta, Graph& g, int c) const;
};

// appends x ⊙ (1 + Δγ) + β, with Δγ and β rows [first, first + |x|) and
// [first + beta_shift, ...) of the generator node gen
int trace_film(Graph& g, int x, int gen, int first, int beta_shift);

// y = x ⊙ (1 + dgamma) + beta, all shaped like x
template <class T>
void film_forward(const CRef<T>& x, const CRef<T>& dgamma, const CRef<T>& beta, MRef<T> y);
// from dy: dL/dΔγ = dy ⊙ x, dL/dβ = dy, and (when dx is given) dL/dx = dy ⊙ (1 + Δγ)
template <class T>
void film_backward(const CRef<T>& x, const CRef<T>& dgamma, const CRef<T>& dy,
                   MRef<T> d_dgamma, MRef<T> d_beta, Mat<T>* dx);

}  // namespace gear::policies
