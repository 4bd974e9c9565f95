// Elementary layers with hand-written backward passes: dense (affine), ELU, tanh and the
// logistic sigmoid. A layer is a descriptor (sizes + offsets into the flat parameter
// vector; the "model"); parameters, caches and gradients are passed in (the "data"), so
// one network object serves any number of threads. Templated on the scalar so that the
// gradient tests run in double; the agent runs float.
#pragma once
#include <string>

#include "physics/rng.h"
#include "policies/graph.h"
#include "policies/tensor.h"

namespace gear::policies {

// y = W x + b; W is out × in (column-major in the parameter vector), b is out
template <class T>
struct Dense {
  int in = 0;
  int out = 0;
  int w = 0;  // offset of W
  int b = 0;  // offset of b
  Dense() = default;
  Dense(ParamLayout& layout, const std::string& name, int in_dim, int out_dim);

  // W ~ N(0, gain² / in), b = 0 (gain 0 gives an all-zero layer)
  void init(T* theta, Rng& rng, double gain) const;
  // y is resized to out × B
  void forward(const T* theta, const CRef<T>& x, Mat<T>& y) const;
  // accumulates dL/dW and dL/db into grad; writes dL/dx when dx is not null
  void backward(const T* theta, const CRef<T>& x, const CRef<T>& dy, T* grad,
                Mat<T>* dx) const;
  // appends y = W a + b to an inference graph (weights copied as float)
  int trace(const T* theta, Graph& g, int a) const;
};

// ELU(x) = x for x > 0, exp(x) − 1 otherwise; the derivative is recovered from the output
template <class T>
void elu_forward(const CRef<T>& x, Mat<T>& y);
// d ← d ⊙ ELU'(·), where y is the forward output
template <class T>
void elu_backward(const CRef<T>& y, Mat<T>& d);

template <class T>
void tanh_forward(const CRef<T>& x, Mat<T>& y);
template <class T>
void tanh_backward(const CRef<T>& y, Mat<T>& d);

template <class T>
void sigmoid_forward(const CRef<T>& x, Mat<T>& y);
template <class T>
void sigmoid_backward(const CRef<T>& y, Mat<T>& d);

}  // namespace gear::policies
