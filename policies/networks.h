// The networks an agent is made of: one interface (Network<T>) and its three
// architectures — MLP (cmd concatenated or FiLM per hidden layer), EMLP (SO(2)-equivariant,
// cmd as trivial inputs, FiLM before grouping or IFiLM per block) and the Xing et al.
// shared-plus-task encoder network. Each maps a normalised observation (in_dim × B) and
// the task index of every column to out_dim × B (actor mean, or value after head
// selection). The architecture is the model (const, shared by threads); parameters,
// caches and gradients are the data, so forward/backward are const and thread-safe given
// one cache per thread.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "policies/equivariant.h"
#include "policies/heads.h"

namespace gear::policies {

using TaskRef = Eigen::Ref<const Eigen::VectorXi>;

template <class T>
class Network {
 public:
  struct Cache {
    virtual ~Cache() = default;
  };
  virtual ~Network() = default;
  const ParamLayout& layout() const { return layout_; }
  int param_count() const { return layout_.size(); }
  int in_dim() const { return in_dim_; }
  int out_dim() const { return out_dim_; }

  virtual void init(T* theta, Rng& rng) const = 0;
  virtual std::unique_ptr<Cache> make_cache() const = 0;
  // x: in_dim × B (normalised), task: B indices in [0, kTaskCount); y: out_dim × B
  virtual void forward(const T* theta, const CRef<T>& x, const TaskRef& task, Cache& cache,
                       MRef<T> y) const = 0;
  // after forward() on the same cache: accumulates dL/dθ into grad (param_count) and, if
  // dx is given, writes dL/dx (in_dim × B)
  virtual void backward(const T* theta, const CRef<T>& dy, Cache& cache, T* grad,
                        Mat<T>* dx) const = 0;
  // appends forward() for one column to an inference graph: x is the node of the
  // normalised observation (in_dim), the task comes from the graph's raw observation;
  // returns the output node (out_dim)
  virtual int trace(const T* theta, Graph& g, int x) const = 0;

 protected:
  ParamLayout layout_;
  int in_dim_ = 0;
  int out_dim_ = 0;
};

struct MlpSpec {
  int in_dim = 0;
  std::vector<int> x_rows;  // observation rows fed to the trunk
  std::vector<int> c_rows;  // rows fed to the FiLM generator; empty: no FiLM
  int hidden = 128;
  int layers = 2;
  int film_hidden = 64;
  int out_dim = 4;          // 4 (mean) or 1 (value)
  HeadKind head = HeadKind::mean;
  int heads = 1;            // multi_value: number of heads
  double out_gain = 1.0;    // init gain of the output layer
};

enum class EmlpConditioning {
  none,                  // cmd (if used) enters as trivial inputs
  film_before_grouping,  // GEAR: FiLM on the raw state features, then grouping
  ifilm,                 // IFiLM after every equivariant linear map
};

struct EmlpSpec {
  int in_dim = 0;
  std::vector<int> s_rows;        // ρ₀ input rows
  std::vector<PairRows> z_pairs;  // ρ₁ input pairs
  EmlpConditioning cond = EmlpConditioning::none;
  std::vector<int> c_rows;        // generator input rows (FiLM / IFiLM)
  std::vector<int> film_rows;     // rows modulated before grouping
  int scalars = 64;               // ELU scalars per block
  int fields = 32;                // ρ₁ fields per block
  int blocks = 2;
  int film_hidden = 64;
  std::vector<int> out_s_rows;        // raw output rows from the invariant readout
  std::vector<PairRows> out_z_pairs;  // raw output pairs from the vector readout
  int out_dim = 4;
  HeadKind head = HeadKind::mean;
  int heads = 1;
  double out_gain = 1.0;
};

struct XingSpec {
  int in_dim = 0;
  int hidden = 128;
  int layers = 2;      // shared encoder depth
  int tasks = 4;
  bool actor = true;   // actor: merged → MLP → mean; critic: merged → per-task value MLPs
  int out_dim = 4;
  double out_gain = 1.0;
};

template <class T>
std::unique_ptr<Network<T>> make_mlp(const MlpSpec& spec);
template <class T>
std::unique_ptr<Network<T>> make_emlp(const EmlpSpec& spec);
template <class T>
std::unique_ptr<Network<T>> make_xing(const XingSpec& spec);

}  // namespace gear::policies
