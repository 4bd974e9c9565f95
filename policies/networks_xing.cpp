// Xing et al. (2025) multi-task baseline: a shared encoder (MLP over the whole
// observation, cmd included) and one task encoder per task (the column's task picks
// which), concatenated; the actor maps the merged features through one hidden layer to the
// mean, the critic through one per-task value MLP (one critic per task). Task-specific
// parts run on the gathered columns of their task only.
// Deviation, written down: the paper's encoders feed both actor and critic; here actor and
// critic each own a copy, since the actor sees noisy and the critic privileged inputs, and
// sharing would couple the PPO policy and value losses through one set of weights.
#include <stdexcept>
#include <utility>

#include "policies/networks.h"

namespace gear::policies {
namespace {

template <class T>
class XingNet final : public Network<T> {
 public:
  explicit XingNet(const XingSpec& s) : spec_(s), task_width_(std::max(1, s.hidden / 2)) {
    if (s.layers < 1 || s.tasks < 1) throw std::invalid_argument("XingNet: bad sizes");
    this->in_dim_ = s.in_dim;
    this->out_dim_ = s.actor ? s.out_dim : 1;
    auto& L = this->layout_;
    int in = s.in_dim;
    for (int l = 0; l < s.layers; ++l) {
      shared_.emplace_back(L, "shared" + std::to_string(l), in, s.hidden);
      in = s.hidden;
    }
    for (int k = 0; k < s.tasks; ++k)
      task_enc_.emplace_back(L, "task_encoder" + std::to_string(k), s.in_dim, task_width_);
    merged_ = s.hidden + task_width_;
    if (s.actor) {
      head_h_.emplace_back(L, "actor_hidden", merged_, s.hidden);
      head_o_.emplace_back(L, "mean", s.hidden, s.out_dim);
    } else {
      for (int k = 0; k < s.tasks; ++k) {
        head_h_.emplace_back(L, "critic" + std::to_string(k) + ".hidden", merged_, s.hidden);
        head_o_.emplace_back(L, "critic" + std::to_string(k) + ".value", s.hidden, 1);
      }
    }
  }

  void init(T* theta, Rng& rng) const override {
    for (const auto& d : shared_) d.init(theta, rng, 1.0);
    for (const auto& d : task_enc_) d.init(theta, rng, 1.0);
    for (const auto& d : head_h_) d.init(theta, rng, 1.0);
    for (const auto& d : head_o_) d.init(theta, rng, spec_.out_gain);
  }

  struct PerTask {
    std::vector<int> cols;
    Mat<T> x, e, m, h, o, d0, d1;
  };
  struct C final : Network<T>::Cache {
    Mat<T> x, merged, yraw, dmerged, d0, d1;
    std::vector<Mat<T>> sh;
    std::vector<PerTask> t;
    Mat<T> dx_acc;
  };
  std::unique_ptr<typename Network<T>::Cache> make_cache() const override {
    auto c = std::make_unique<C>();
    c->sh.resize(shared_.size());
    c->t.resize(spec_.tasks);
    return c;
  }

  void forward(const T* theta, const CRef<T>& x, const TaskRef& task,
               typename Network<T>::Cache& cache, MRef<T> y) const override {
    auto& c = static_cast<C&>(cache);
    const Eigen::Index B = x.cols();
    if (x.rows() != spec_.in_dim || task.size() != B || y.cols() != B || y.rows() != this->out_dim_)
      throw std::invalid_argument("XingNet::forward: shape mismatch (x " +
                                  std::to_string(x.rows()) + "x" + std::to_string(B) +
                                  ", expected " + std::to_string(spec_.in_dim) + " rows)");
    c.x = x;
    for (auto& pt : c.t) pt.cols.clear();
    for (Eigen::Index b = 0; b < B; ++b) {
      if (task(b) < 0 || task(b) >= spec_.tasks)
        throw std::invalid_argument("XingNet: task index " + std::to_string(task(b)) +
                                    " outside [0, " + std::to_string(spec_.tasks) + ")");
      c.t[task(b)].cols.push_back(static_cast<int>(b));
    }
    const Mat<T>* h = &c.x;
    for (size_t l = 0; l < shared_.size(); ++l) {
      shared_[l].forward(theta, *h, c.sh[l]);
      elu_forward<T>(c.sh[l], c.sh[l]);
      h = &c.sh[l];
    }
    c.merged.resize(merged_, B);
    c.merged.topRows(spec_.hidden) = *h;
    for (int k = 0; k < spec_.tasks; ++k) {
      auto& pt = c.t[k];
      if (pt.cols.empty()) continue;
      pt.x = c.x(Eigen::all, pt.cols);
      task_enc_[k].forward(theta, pt.x, pt.e);
      elu_forward<T>(pt.e, pt.e);
      c.merged.bottomRows(task_width_)(Eigen::all, pt.cols) = pt.e;
    }
    if (spec_.actor) {
      head_h_[0].forward(theta, c.merged, c.d0);
      elu_forward<T>(c.d0, c.t[0].h);  // actor hidden kept in slot 0
      head_o_[0].forward(theta, c.t[0].h, c.yraw);
      y = c.yraw;
      return;
    }
    for (int k = 0; k < spec_.tasks; ++k) {
      auto& pt = c.t[k];
      if (pt.cols.empty()) continue;
      pt.m = c.merged(Eigen::all, pt.cols);
      head_h_[k].forward(theta, pt.m, pt.h);
      elu_forward<T>(pt.h, pt.h);
      head_o_[k].forward(theta, pt.h, pt.o);
      y(Eigen::all, pt.cols) = pt.o;
    }
  }

  int trace(const T* theta, Graph& g, int x) const override {
    int h = x;
    for (const auto& d : shared_) h = g.unary(GraphOp::elu, d.trace(theta, g, h));
    std::vector<int> enc;
    for (const auto& d : task_enc_) enc.push_back(g.unary(GraphOp::elu, d.trace(theta, g, x)));
    const int merged = g.concat({h, g.select_task(std::move(enc))});
    std::vector<int> out;
    for (size_t k = 0; k < head_h_.size(); ++k)
      out.push_back(head_o_[k].trace(theta, g, g.unary(GraphOp::elu, head_h_[k].trace(theta, g, merged))));
    return spec_.actor ? out[0] : g.select_task(std::move(out));
  }

  void backward(const T* theta, const CRef<T>& dy, typename Network<T>::Cache& cache, T* grad,
                Mat<T>* dx) const override {
    auto& c = static_cast<C&>(cache);
    const Eigen::Index B = c.x.cols();
    if (dy.rows() != this->out_dim_ || dy.cols() != B)
      throw std::invalid_argument("XingNet::backward: dy shape mismatch");
    c.dmerged.resize(merged_, B);
    if (spec_.actor) {
      head_o_[0].backward(theta, c.t[0].h, dy, grad, &c.d1);
      elu_backward<T>(c.t[0].h, c.d1);
      head_h_[0].backward(theta, c.merged, c.d1, grad, &c.dmerged);
    } else {
      for (int k = 0; k < spec_.tasks; ++k) {
        auto& pt = c.t[k];
        if (pt.cols.empty()) continue;
        pt.d0 = dy(Eigen::all, pt.cols);
        head_o_[k].backward(theta, pt.h, pt.d0, grad, &pt.d1);
        elu_backward<T>(pt.h, pt.d1);
        head_h_[k].backward(theta, pt.m, pt.d1, grad, &pt.d0);
        c.dmerged(Eigen::all, pt.cols) = pt.d0;
      }
    }
    if (dx) dx->setZero(spec_.in_dim, B);
    // task encoders
    for (int k = 0; k < spec_.tasks; ++k) {
      auto& pt = c.t[k];
      if (pt.cols.empty()) continue;
      pt.d0 = c.dmerged.bottomRows(task_width_)(Eigen::all, pt.cols);
      elu_backward<T>(pt.e, pt.d0);
      task_enc_[k].backward(theta, pt.x, pt.d0, grad, dx ? &pt.d1 : nullptr);
      if (dx) (*dx)(Eigen::all, pt.cols) += pt.d1;
    }
    // shared encoder
    c.d0 = c.dmerged.topRows(spec_.hidden);
    Mat<T>* d = &c.d0;
    Mat<T>* spare = &c.d1;
    for (int l = static_cast<int>(shared_.size()) - 1; l >= 0; --l) {
      elu_backward<T>(c.sh[l], *d);
      const Mat<T>& in = l > 0 ? c.sh[l - 1] : c.x;
      Mat<T>* dxl = l > 0 ? spare : (dx ? &c.dx_acc : nullptr);
      shared_[l].backward(theta, in, *d, grad, dxl);
      std::swap(d, spare);
    }
    if (dx) *dx += c.dx_acc;
  }

 private:
  XingSpec spec_;
  int task_width_;
  int merged_ = 0;
  std::vector<Dense<T>> shared_, task_enc_, head_h_, head_o_;
};

}  // namespace

template <class T>
std::unique_ptr<Network<T>> make_xing(const XingSpec& spec) {
  return std::make_unique<XingNet<T>>(spec);
}
template std::unique_ptr<Network<float>> make_xing<float>(const XingSpec&);
template std::unique_ptr<Network<double>> make_xing<double>(const XingSpec&);

}  // namespace gear::policies
