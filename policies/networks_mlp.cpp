// MLP network: gathered observation rows → [Dense → (FiLM) → ELU] × layers → Dense, then
// the head. With FiLM, the command rows drive one generator that emits (Δγ, β) for every
// hidden layer and the command is not concatenated to the trunk input.
#include <stdexcept>
#include <utility>

#include "policies/networks.h"

namespace gear::policies {
namespace {

template <class T>
class MlpNet final : public Network<T> {
 public:
  explicit MlpNet(const MlpSpec& spec) : spec_(spec), film_(!spec.c_rows.empty()) {
    if (spec.x_rows.empty() || spec.layers < 1 || spec.hidden < 1)
      throw std::invalid_argument("MlpNet: empty input or no hidden layer");
    this->in_dim_ = spec.in_dim;
    this->out_dim_ = spec.head == HeadKind::multi_value ? 1 : spec.out_dim;
    auto& L = this->layout_;
    int in = static_cast<int>(spec.x_rows.size());
    for (int l = 0; l < spec.layers; ++l) {
      trunk_.emplace_back(L, "trunk" + std::to_string(l), in, spec.hidden);
      in = spec.hidden;
    }
    raw_rows_ = spec.head == HeadKind::multi_value ? spec.heads : spec.out_dim;
    out_ = Dense<T>(L, spec.head == HeadKind::mean ? "mean" : "value_heads", in, raw_rows_);
    if (film_)
      gen_ = FilmGenerator<T>(L, "film", static_cast<int>(spec.c_rows.size()), spec.film_hidden,
                              2 * spec.hidden * spec.layers);
  }

  void init(T* theta, Rng& rng) const override {
    for (const auto& d : trunk_) d.init(theta, rng, 1.0);
    out_.init(theta, rng, spec_.out_gain);
    if (film_) gen_.init(theta, rng);
  }

  struct C final : Network<T>::Cache {
    Mat<T> x_in, c_in, yraw, d0, d1, dx_in, dc, dg, dyraw;
    std::vector<Mat<T>> z, h;
    typename FilmGenerator<T>::Cache gc;
    Eigen::VectorXi task;
  };
  std::unique_ptr<typename Network<T>::Cache> make_cache() const override {
    auto c = std::make_unique<C>();
    c->z.resize(trunk_.size());
    c->h.resize(trunk_.size());
    return c;
  }

  void forward(const T* theta, const CRef<T>& x, const TaskRef& task,
               typename Network<T>::Cache& cache, MRef<T> y) const override {
    auto& c = static_cast<C&>(cache);
    if (x.rows() != spec_.in_dim || task.size() != x.cols() || y.cols() != x.cols() ||
        y.rows() != this->out_dim_)
      throw std::invalid_argument("MlpNet::forward: shape mismatch (x " +
                                  std::to_string(x.rows()) + "x" + std::to_string(x.cols()) +
                                  ", expected " + std::to_string(spec_.in_dim) + " rows)");
    const int H = spec_.hidden;
    c.x_in = x(spec_.x_rows, Eigen::all);
    if (film_) {
      c.c_in = x(spec_.c_rows, Eigen::all);
      gen_.forward(theta, c.c_in, c.gc);
    }
    const Mat<T>* h = &c.x_in;
    for (size_t l = 0; l < trunk_.size(); ++l) {
      trunk_[l].forward(theta, *h, c.z[l]);
      if (film_) {
        const int r = 2 * H * static_cast<int>(l);
        c.h[l].resize(H, x.cols());
        film_forward<T>(c.z[l], c.gc.g.middleRows(r, H), c.gc.g.middleRows(r + H, H), c.h[l]);
        elu_forward<T>(c.h[l], c.h[l]);
      } else {
        elu_forward<T>(c.z[l], c.h[l]);
      }
      h = &c.h[l];
    }
    out_.forward(theta, *h, c.yraw);
    if (spec_.head == HeadKind::multi_value) {
      c.task = task;
      select_heads<T>(c.yraw, task, y);
    } else {
      y = c.yraw;
    }
  }

  int trace(const T* theta, Graph& g, int x) const override {
    const int H = spec_.hidden;
    const int gen = film_ ? gen_.trace(theta, g, g.gather(x, spec_.c_rows)) : -1;
    int h = g.gather(x, spec_.x_rows);
    for (size_t l = 0; l < trunk_.size(); ++l) {
      int z = trunk_[l].trace(theta, g, h);
      if (film_) z = trace_film(g, z, gen, 2 * H * static_cast<int>(l), H);
      h = g.unary(GraphOp::elu, z);
    }
    const int y = out_.trace(theta, g, h);
    return spec_.head == HeadKind::multi_value ? trace_select_heads(g, y) : y;
  }

  void backward(const T* theta, const CRef<T>& dy, typename Network<T>::Cache& cache, T* grad,
                Mat<T>* dx) const override {
    auto& c = static_cast<C&>(cache);
    const Eigen::Index B = c.x_in.cols();
    if (dy.rows() != this->out_dim_ || dy.cols() != B)
      throw std::invalid_argument("MlpNet::backward: dy shape mismatch");
    const int H = spec_.hidden;
    const int L = static_cast<int>(trunk_.size());
    Mat<T>* d = &c.d0;
    Mat<T>* spare = &c.d1;
    if (spec_.head == HeadKind::multi_value) {
      scatter_heads<T>(dy, c.task, c.dyraw, raw_rows_);
      out_.backward(theta, c.h[L - 1], c.dyraw, grad, d);
    } else {
      out_.backward(theta, c.h[L - 1], dy, grad, d);
    }
    if (film_) c.dg.resize(gen_.out_dim, B);
    for (int l = L - 1; l >= 0; --l) {
      elu_backward<T>(c.h[l], *d);
      if (film_) {
        const int r = 2 * H * l;
        film_backward<T>(c.z[l], c.gc.g.middleRows(r, H), *d, c.dg.middleRows(r, H),
                         c.dg.middleRows(r + H, H), spare);
        std::swap(d, spare);
      }
      const Mat<T>& in = l > 0 ? c.h[l - 1] : c.x_in;
      Mat<T>* dxl = l > 0 ? spare : (dx ? &c.dx_in : nullptr);
      trunk_[l].backward(theta, in, *d, grad, dxl);
      std::swap(d, spare);
    }
    if (film_) gen_.backward(theta, c.c_in, c.dg, c.gc, grad, dx ? &c.dc : nullptr);
    if (dx) {
      dx->setZero(spec_.in_dim, B);
      (*dx)(spec_.x_rows, Eigen::all) += c.dx_in;
      if (film_) (*dx)(spec_.c_rows, Eigen::all) += c.dc;
    }
  }

 private:
  MlpSpec spec_;
  bool film_;
  int raw_rows_ = 0;
  std::vector<Dense<T>> trunk_;
  Dense<T> out_;
  FilmGenerator<T> gen_;
};

}  // namespace

template <class T>
std::unique_ptr<Network<T>> make_mlp(const MlpSpec& spec) {
  return std::make_unique<MlpNet<T>>(spec);
}
template std::unique_ptr<Network<float>> make_mlp<float>(const MlpSpec&);
template std::unique_ptr<Network<double>> make_mlp<double>(const MlpSpec&);

}  // namespace gear::policies
