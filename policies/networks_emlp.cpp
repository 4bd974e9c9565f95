// EMLP network: (optional FiLM on the raw state rows) → grouping into ρ₀ rows and ρ₁
// pairs → EquiBlock × blocks (optional IFiLM in each) → invariant readout (dense on the
// last block's scalars, which include the field norms) and optional vector readout
// (EquiLinear on the last block's fields) → head.
//
// FiLM before grouping (GEAR) modulates each raw coordinate separately: x and y of a pair
// get different γ and a β, so the result is NOT equivariant once FiLM leaves the identity
// — the paper's "controlled symmetry breaking". At initialisation (Δγ = β = 0) it is.
#include <stdexcept>
#include <utility>

#include "policies/networks.h"

namespace gear::policies {
namespace {

template <class T>
class EmlpNet final : public Network<T> {
 public:
  explicit EmlpNet(const EmlpSpec& spec) : spec_(spec) {
    if (spec.z_pairs.empty() || spec.blocks < 1 || spec.out_s_rows.empty())
      throw std::invalid_argument("EmlpNet: needs ρ₁ inputs, a block and scalar outputs");
    this->in_dim_ = spec.in_dim;
    this->out_dim_ = spec.head == HeadKind::multi_value ? 1 : spec.out_dim;
    raw_rows_ = spec.head == HeadKind::multi_value ? spec.heads : spec.out_dim;
    if (static_cast<int>(spec.out_s_rows.size() + 2 * spec.out_z_pairs.size()) != raw_rows_)
      throw std::invalid_argument("EmlpNet: readout rows do not cover the output");
    for (const auto& p : spec.z_pairs) {
      zx_rows_.push_back(p.x);
      zy_rows_.push_back(p.y);
    }
    auto& L = this->layout_;
    int s_in = static_cast<int>(spec.s_rows.size());
    int z_in = static_cast<int>(spec.z_pairs.size());
    if (s_in == 0) throw std::invalid_argument("EmlpNet: needs ρ₀ inputs");
    int mod_rows = 0;
    for (int l = 0; l < spec.blocks; ++l) {
      blocks_.emplace_back(L, "block" + std::to_string(l), s_in, z_in, spec.scalars, spec.fields);
      mod_row_.push_back(mod_rows);
      mod_rows += blocks_.back().ifilm_rows();
      s_in = blocks_.back().s_out_dim();
      z_in = blocks_.back().z_out_dim();
    }
    const std::string head = spec.head == HeadKind::mean ? "mean" : "value_heads";
    r0_ = Dense<T>(L, head + ".invariant", s_in, static_cast<int>(spec.out_s_rows.size()));
    if (!spec.out_z_pairs.empty())
      r1_ = EquiLinear<T>(L, head + ".vector", z_in, static_cast<int>(spec.out_z_pairs.size()));
    if (spec.cond == EmlpConditioning::film_before_grouping) {
      if (spec.film_rows.empty() || spec.c_rows.empty())
        throw std::invalid_argument("EmlpNet: FiLM before grouping needs film and cmd rows");
      gen_ = FilmGenerator<T>(L, "film", static_cast<int>(spec.c_rows.size()), spec.film_hidden,
                              2 * static_cast<int>(spec.film_rows.size()));
    } else if (spec.cond == EmlpConditioning::ifilm) {
      if (spec.c_rows.empty()) throw std::invalid_argument("EmlpNet: IFiLM needs cmd rows");
      gen_ = FilmGenerator<T>(L, "ifilm", static_cast<int>(spec.c_rows.size()), spec.film_hidden,
                              mod_rows);
    }
  }

  void init(T* theta, Rng& rng) const override {
    for (const auto& b : blocks_) b.init(theta, rng);
    r0_.init(theta, rng, spec_.out_gain);
    if (!spec_.out_z_pairs.empty()) r1_.init(theta, rng, spec_.out_gain);
    if (spec_.cond != EmlpConditioning::none) gen_.init(theta, rng);
  }

  struct C final : Network<T>::Cache {
    Mat<T> x, c_in, xf, dxf, dxf2, xm, s0, z0, rs, rz, yraw, dyraw, drs, drz, ds[2], dz[2], ds_in, dz_in, dxm, dc, dg;
    typename FilmGenerator<T>::Cache gc;
    typename EquiLinear<T>::Cache r1c;
    std::vector<typename EquiBlock<T>::Cache> bc;
    Eigen::VectorXi task;
  };
  std::unique_ptr<typename Network<T>::Cache> make_cache() const override {
    auto c = std::make_unique<C>();
    c->bc.resize(blocks_.size());
    return c;
  }

  void forward(const T* theta, const CRef<T>& x, const TaskRef& task,
               typename Network<T>::Cache& cache, MRef<T> y) const override {
    auto& c = static_cast<C&>(cache);
    if (x.rows() != spec_.in_dim || task.size() != x.cols() || y.cols() != x.cols() ||
        y.rows() != this->out_dim_)
      throw std::invalid_argument("EmlpNet::forward: shape mismatch (x " +
                                  std::to_string(x.rows()) + "x" + std::to_string(x.cols()) +
                                  ", expected " + std::to_string(spec_.in_dim) + " rows)");
    const Eigen::Index B = x.cols();
    const bool prefilm = spec_.cond == EmlpConditioning::film_before_grouping;
    const bool ifilm = spec_.cond == EmlpConditioning::ifilm;
    if (prefilm || ifilm) {
      c.c_in = x(spec_.c_rows, Eigen::all);
      gen_.forward(theta, c.c_in, c.gc);
    }
    // FiLM before grouping: per raw coordinate, x ⊙ (1 + Δγ) + β
    const Mat<T>* src = nullptr;
    if (prefilm) {
      // gathered into a contiguous block first: row-wise work on column-major data strides
      // through memory and was the bulk of this network's cost
      const int nf = static_cast<int>(spec_.film_rows.size());
      c.x = x;
      c.xf = x(spec_.film_rows, Eigen::all);
      c.xm = x;
      c.dxf.resize(nf, B);
      film_forward<T>(c.xf, c.gc.g.topRows(nf), c.gc.g.bottomRows(nf), c.dxf);
      c.xm(spec_.film_rows, Eigen::all) = c.dxf;
      src = &c.xm;
    } else {
      c.x = x;
      src = &c.x;
    }
    // grouping: ρ₀ rows, and ρ₁ pairs as [x components; y components]
    const int P = static_cast<int>(spec_.z_pairs.size());
    c.s0 = (*src)(spec_.s_rows, Eigen::all);
    c.z0.resize(2 * P, B);
    c.z0.topRows(P) = (*src)(zx_rows_, Eigen::all);
    c.z0.bottomRows(P) = (*src)(zy_rows_, Eigen::all);
    const Mat<T>* s = &c.s0;
    const Mat<T>* z = &c.z0;
    for (size_t l = 0; l < blocks_.size(); ++l) {
      blocks_[l].forward(theta, *s, *z, c.bc[l], ifilm ? &c.gc.g : nullptr, mod_row_[l]);
      s = &c.bc[l].s_out;
      z = &c.bc[l].z_out;
    }
    r0_.forward(theta, *s, c.rs);
    c.yraw.resize(raw_rows_, B);
    c.yraw(spec_.out_s_rows, Eigen::all) = c.rs;
    if (!spec_.out_z_pairs.empty()) {
      r1_.forward(theta, *z, c.r1c, c.rz);
      const int Q = static_cast<int>(spec_.out_z_pairs.size());
      for (int q = 0; q < Q; ++q) {
        c.yraw.row(spec_.out_z_pairs[q].x) = c.rz.row(q);
        c.yraw.row(spec_.out_z_pairs[q].y) = c.rz.row(Q + q);
      }
    }
    if (spec_.head == HeadKind::multi_value) {
      c.task = task;
      select_heads<T>(c.yraw, task, y);
    } else {
      y = c.yraw;
    }
  }

  int trace(const T* theta, Graph& g, int x) const override {
    const bool prefilm = spec_.cond == EmlpConditioning::film_before_grouping;
    const bool ifilm = spec_.cond == EmlpConditioning::ifilm;
    const int gen = prefilm || ifilm ? gen_.trace(theta, g, g.gather(x, spec_.c_rows)) : -1;
    int src = x;
    if (prefilm) {
      // the modulated rows replace theirs: concat [x; x_f'] and gather each row's source
      const int nf = static_cast<int>(spec_.film_rows.size());
      const int xf = trace_film(g, g.gather(x, spec_.film_rows), gen, 0, nf);
      std::vector<int> from(static_cast<size_t>(spec_.in_dim));
      for (int r = 0; r < spec_.in_dim; ++r) from[static_cast<size_t>(r)] = r;
      for (int k = 0; k < nf; ++k) from[static_cast<size_t>(spec_.film_rows[k])] = spec_.in_dim + k;
      src = g.gather(g.concat({x, xf}), std::move(from));
    }
    std::vector<int> zrows(zx_rows_);
    zrows.insert(zrows.end(), zy_rows_.begin(), zy_rows_.end());
    int s = g.gather(src, spec_.s_rows);
    int z = g.gather(src, std::move(zrows));
    for (size_t l = 0; l < blocks_.size(); ++l)
      blocks_[l].trace(theta, g, s, z, ifilm ? gen : -1, mod_row_[l], s, z);
    // raw output rows: the invariant readout's, then the vector readout's [x..; y..]
    const int rs = r0_.trace(theta, g, s);
    std::vector<int> from(static_cast<size_t>(raw_rows_));
    const int S = static_cast<int>(spec_.out_s_rows.size());
    for (int i = 0; i < S; ++i) from[static_cast<size_t>(spec_.out_s_rows[i])] = i;
    int raw = rs;
    if (!spec_.out_z_pairs.empty()) {
      const int Q = static_cast<int>(spec_.out_z_pairs.size());
      for (int q = 0; q < Q; ++q) {
        from[static_cast<size_t>(spec_.out_z_pairs[q].x)] = S + q;
        from[static_cast<size_t>(spec_.out_z_pairs[q].y)] = S + Q + q;
      }
      raw = g.concat({rs, r1_.trace(theta, g, z)});
    }
    const int y = g.gather(raw, std::move(from));
    return spec_.head == HeadKind::multi_value ? trace_select_heads(g, y) : y;
  }

  void backward(const T* theta, const CRef<T>& dy, typename Network<T>::Cache& cache, T* grad,
                Mat<T>* dx) const override {
    auto& c = static_cast<C&>(cache);
    const Eigen::Index B = c.x.cols();
    if (dy.rows() != this->out_dim_ || dy.cols() != B)
      throw std::invalid_argument("EmlpNet::backward: dy shape mismatch");
    const bool prefilm = spec_.cond == EmlpConditioning::film_before_grouping;
    const bool ifilm = spec_.cond == EmlpConditioning::ifilm;
    const Mat<T>* dyr = nullptr;
    if (spec_.head == HeadKind::multi_value) {
      scatter_heads<T>(dy, c.task, c.dyraw, raw_rows_);
    } else {
      c.dyraw = dy;
    }
    dyr = &c.dyraw;
    const int Lb = static_cast<int>(blocks_.size());
    const Mat<T>& sL = c.bc[Lb - 1].s_out;
    const Mat<T>& zL = c.bc[Lb - 1].z_out;
    c.drs = (*dyr)(spec_.out_s_rows, Eigen::all);
    int cur = 0;
    r0_.backward(theta, sL, c.drs, grad, &c.ds[cur]);
    if (!spec_.out_z_pairs.empty()) {
      const int Q = static_cast<int>(spec_.out_z_pairs.size());
      c.drz.resize(2 * Q, B);
      for (int q = 0; q < Q; ++q) {
        c.drz.row(q) = dyr->row(spec_.out_z_pairs[q].x);
        c.drz.row(Q + q) = dyr->row(spec_.out_z_pairs[q].y);
      }
      r1_.backward(theta, zL, c.drz, c.r1c, grad, &c.dz[cur]);
    } else {
      c.dz[cur].setZero(2 * blocks_.back().z_out_dim(), B);
    }
    if (ifilm) c.dg.resize(gen_.out_dim, B);
    const bool need_input_grad = dx != nullptr || prefilm;
    // hidden-block gradients ping-pong between two equally sized buffers; the input
    // gradients get their own (a buffer that changed size every call would be
    // reallocated every call)
    for (int l = Lb - 1; l >= 0; --l) {
      const Mat<T>& s_in = l > 0 ? c.bc[l - 1].s_out : c.s0;
      const Mat<T>& z_in = l > 0 ? c.bc[l - 1].z_out : c.z0;
      const bool want = l > 0 || need_input_grad;
      Mat<T>* ds = l > 0 ? &c.ds[1 - cur] : &c.ds_in;
      Mat<T>* dz = l > 0 ? &c.dz[1 - cur] : &c.dz_in;
      blocks_[l].backward(theta, s_in, z_in, c.ds[cur], c.dz[cur], c.bc[l], grad,
                          want ? ds : nullptr, want ? dz : nullptr, ifilm ? &c.gc.g : nullptr,
                          ifilm ? &c.dg : nullptr, mod_row_[l]);
      cur = 1 - cur;
    }
    if (!need_input_grad) {
      if (ifilm) gen_.backward(theta, c.c_in, c.dg, c.gc, grad, nullptr);
      return;
    }
    // ungroup: gradient w.r.t. the (modulated) raw rows
    const int P = static_cast<int>(spec_.z_pairs.size());
    c.dxm.setZero(spec_.in_dim, B);
    c.dxm(spec_.s_rows, Eigen::all) += c.ds_in;
    c.dxm(zx_rows_, Eigen::all) += c.dz_in.topRows(P);
    c.dxm(zy_rows_, Eigen::all) += c.dz_in.bottomRows(P);
    if (prefilm) {
      const int nf = static_cast<int>(spec_.film_rows.size());
      c.dg.resize(gen_.out_dim, B);
      c.dxf = c.dxm(spec_.film_rows, Eigen::all);
      film_backward<T>(c.xf, c.gc.g.topRows(nf), c.dxf, c.dg.topRows(nf), c.dg.bottomRows(nf),
                       &c.dxf2);
      c.dxm(spec_.film_rows, Eigen::all) = c.dxf2;
    }
    if (prefilm || ifilm) gen_.backward(theta, c.c_in, c.dg, c.gc, grad, dx ? &c.dc : nullptr);
    if (dx) {
      *dx = c.dxm;
      if (prefilm || ifilm) (*dx)(spec_.c_rows, Eigen::all) += c.dc;
    }
  }

 private:
  EmlpSpec spec_;
  int raw_rows_ = 0;
  std::vector<int> zx_rows_, zy_rows_;
  std::vector<EquiBlock<T>> blocks_;
  std::vector<int> mod_row_;
  Dense<T> r0_;
  EquiLinear<T> r1_;
  FilmGenerator<T> gen_;
};

}  // namespace

template <class T>
std::unique_ptr<Network<T>> make_emlp(const EmlpSpec& spec) {
  return std::make_unique<EmlpNet<T>>(spec);
}
template std::unique_ptr<Network<float>> make_emlp<float>(const EmlpSpec&);
template std::unique_ptr<Network<double>> make_emlp<double>(const EmlpSpec&);

}  // namespace gear::policies
