// Output heads: the Gaussian policy head (network mean, state-independent log-std) and
// the value heads (one head, or one per task with the active task's head selected per
// column — only that head sees a gradient, since the others' outputs are not used).
#pragma once
#include <vector>

#include "policies/film.h"

namespace gear::policies {

enum class HeadKind {
  mean,         // the raw network output (actor mean)
  value,        // one value head
  multi_value,  // one value head per task, selected by the task index
};

// state-independent log-std; param_of_action[i] is the log-std parameter of action i
// (equivariant-action variants tie ω_x and ω_y so the Gaussian stays isotropic in x-y)
struct GaussianHead {
  std::vector<int> param_of_action;
  int params = 0;
  int offset = 0;  // in the agent's flat parameter vector
  template <class T>
  void log_std(const T* theta, Vec<T>& out) const {
    out.resize(static_cast<Eigen::Index>(param_of_action.size()));
    for (size_t i = 0; i < param_of_action.size(); ++i) out(i) = theta[offset + param_of_action[i]];
  }
  // grad[param] += Σ_{actions of that param} d_log_std[action]
  template <class T, class D>
  void accumulate(const D& d_log_std, T* grad) const {
    for (size_t i = 0; i < param_of_action.size(); ++i)
      grad[offset + param_of_action[i]] += static_cast<T>(d_log_std(i));
  }
};

// value(b) = heads(task(b), b); throws on a task index outside [0, K)
template <class T>
void select_heads(const CRef<T>& heads, const Eigen::Ref<const Eigen::VectorXi>& task,
                  MRef<T> value);
// dheads = 0 except dheads(task(b), b) = dvalue(b)
// graph form of select_heads: row task of the heads node
int trace_select_heads(Graph& g, int heads);
template <class T>
void scatter_heads(const CRef<T>& dvalue, const Eigen::Ref<const Eigen::VectorXi>& task,
                   Mat<T>& dheads, int heads);

}  // namespace gear::policies
