// SO(2)-equivariant building blocks (SPEC §5). Features come in two kinds: ρ₀ scalars
// (s, m × B) and ρ₁ fields (z, 2n × B stored [x_1..x_n; y_1..y_n], each (x_k, y_k) a
// planar vector that rotates with the group element).
//
// Equivariant linear (Schur): ρ₀→ρ₀ is any dense map with bias, ρ₁→ρ₁ is a complex
// weight a + ib per field pair ([[a, −b], [b, a]]), no bias, and the cross terms vanish.
//
// Nonlinearity (EquiBlock) — chosen as "gated norms":
//   s' = [ELU(u); ‖v_k‖_ε]         with ‖v‖_ε = sqrt(|v|² + ε²) − ε
//   z'_k = v_k · σ(g_k)
// where (u, g) = W0 s + b and v = W1 z. Why this choice: the norms carry ρ₁ information
// into the invariant channels (without this step no scalar output could ever depend on
// p_rel x-y); since v_k are learned complex-linear combinations of the input fields,
// ‖a z_i + b z_j‖² contains Re(z_i z̄_j) and Im(z_i z̄_j), so stacked blocks reach every
// quadratic invariant (relative angles between p, v, ω and the R_rel columns) and their
// nonlinear functions. The sigmoid gates let invariants (task, heights, rates about z)
// scale vector features, which a pointwise function on the components cannot do without
// breaking equivariance. ε keeps the norm smooth at zero (FD-checkable, bounded gradient).
// The invariant readout is a dense map on the last block's s' (which holds the norms);
// an equivariant (vector) readout is one more EquiLinear on z'.
#pragma once
#include <string>
#include <vector>

#include "policies/ifilm.h"

namespace gear::policies {

template <class T>
struct EquiLinear {
  int in = 0;   // input fields
  int out = 0;  // output fields
  int a = 0;    // offset of the real parts, out × in
  int b = 0;    // offset of the imaginary parts, out × in

  struct Cache {
    Mat<T> W;   // the real 2out × 2in matrix [[A, −B], [B, A]]
    Mat<T> dW;  // backward scratch
  };

  EquiLinear() = default;
  EquiLinear(ParamLayout& layout, const std::string& name, int in_fields, int out_fields);
  // a, b ~ N(0, gain² / (2 in)) so that each output component has the input's variance
  void init(T* theta, Rng& rng, double gain) const;
  void forward(const T* theta, const CRef<T>& z, Cache& cache, Mat<T>& v) const;
  void backward(const T* theta, const CRef<T>& z, const CRef<T>& dv, Cache& cache, T* grad,
                Mat<T>* dz) const;
  // appends the real 2out × 2in form as a dense map without bias
  int trace(const T* theta, Graph& g, int z) const;
};

// one EMLP block: equivariant linear, optional IFiLM, gated-norm nonlinearity (above)
template <class T>
struct EquiBlock {
  static constexpr double kNormEps = 1e-2;
  int s_in = 0, z_in = 0;  // input scalars, input fields
  int n0 = 0, n1 = 0;      // ELU scalars, fields (= gates = norms)
  Dense<T> lin0;           // s_in → n0 + n1 (ELU inputs, then gates)
  EquiLinear<T> lin1;      // z_in → n1

  struct Cache {
    typename EquiLinear<T>::Cache l1;
    Mat<T> u_pre, v_pre;  // linear outputs (before IFiLM)
    Mat<T> u, v;          // after IFiLM (aliases of *_pre when not modulated)
    Mat<T> g;             // gates σ(u[n0:])
    Mat<T> nrm;           // sqrt(|v|² + ε²)
    Mat<T> s_out, z_out;  // block outputs: [ELU; norms − ε] and gated fields
    Mat<T> du, dv, dg;    // backward scratch
  };

  EquiBlock() = default;
  EquiBlock(ParamLayout& layout, const std::string& name, int scalars_in, int fields_in,
            int scalars, int fields);
  int s_out_dim() const { return n0 + n1; }
  int z_out_dim() const { return n1; }
  // rows of an IFiLM generator output this block reads: [Δγ0; β0; Δγ1]
  int ifilm_rows() const { return 2 * (n0 + n1) + n1; }
  void init(T* theta, Rng& rng) const;
  // mod: generator output G with this block's rows starting at mod_row, or null
  void forward(const T* theta, const CRef<T>& s, const CRef<T>& z, Cache& c,
               const Mat<T>* mod, int mod_row) const;
  // ds_out, dz_out: gradients of the outputs (overwritten as scratch); writes ds, dz when
  // given and dL/dG rows into dmod when mod was given
  void backward(const T* theta, const CRef<T>& s, const CRef<T>& z, Mat<T>& ds_out,
                Mat<T>& dz_out, Cache& c, T* grad, Mat<T>* ds, Mat<T>* dz, const Mat<T>* mod,
                Mat<T>* dmod, int mod_row) const;
  // appends the block on graph nodes s, z (mod: the IFiLM generator node, or −1); writes
  // the output nodes
  void trace(const T* theta, Graph& g, int s, int z, int mod, int mod_row, int& s_out,
             int& z_out) const;
};

// pairs (x row, y row) of a feature vector that form ρ₁ fields
struct PairRows {
  int x = 0;
  int y = 0;
};
// rotates every listed pair of every column of x by angle[col] (tests and diagnostics)
template <class T>
void rotate_pairs(Mat<T>& x, const std::vector<PairRows>& pairs, const Vec<T>& angle);

}  // namespace gear::policies
