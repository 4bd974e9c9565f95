// Value-head selection (see heads.h).
#include "policies/heads.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace gear::policies {

namespace {
void check_task(int t, int heads, Eigen::Index col) {
  if (t < 0 || t >= heads)
    throw std::invalid_argument("value head: task index " + std::to_string(t) + " of column " +
                                std::to_string(col) + " is outside [0, " +
                                std::to_string(heads) + ")");
}
}  // namespace

template <class T>
void select_heads(const CRef<T>& heads, const Eigen::Ref<const Eigen::VectorXi>& task,
                  MRef<T> value) {
  if (task.size() != heads.cols())
    throw std::invalid_argument("value head: " + std::to_string(task.size()) +
                                " task indices for " + std::to_string(heads.cols()) + " columns");
  for (Eigen::Index b = 0; b < heads.cols(); ++b) {
    check_task(task(b), static_cast<int>(heads.rows()), b);
    value(0, b) = heads(task(b), b);
  }
}

int trace_select_heads(Graph& g, int heads) {
  std::vector<int> rows;
  for (int k = 0; k < g.size(heads); ++k) rows.push_back(g.rows(heads, k, 1));
  return g.select_task(std::move(rows));
}

template <class T>
void scatter_heads(const CRef<T>& dvalue, const Eigen::Ref<const Eigen::VectorXi>& task,
                   Mat<T>& dheads, int heads) {
  dheads.setZero(heads, dvalue.cols());
  for (Eigen::Index b = 0; b < dvalue.cols(); ++b) {
    check_task(task(b), heads, b);
    dheads(task(b), b) = dvalue(0, b);
  }
}

#define GEAR_INSTANTIATE(T)                                                           \
  template void select_heads<T>(const CRef<T>&, const Eigen::Ref<const Eigen::VectorXi>&, \
                                MRef<T>);                                             \
  template void scatter_heads<T>(const CRef<T>&, const Eigen::Ref<const Eigen::VectorXi>&, \
                                 Mat<T>&, int);
GEAR_INSTANTIATE(float)
GEAR_INSTANTIATE(double)
#undef GEAR_INSTANTIATE

}  // namespace gear::policies
