// ONNX writer (see onnx_export.h). Every graph node becomes one to three standard ONNX
// ops on [batch, size] tensors; the two data-dependent ops (select_task, mirror) become
// masks computed once from the observation, so the model has no control flow.
#include "deploy/onnx_export.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "deploy/protobuf.h"
#include "harness/command.h"
#include "harness/observation.h"

namespace gear::deploy {
namespace {

using policies::Graph;
using policies::GraphNode;
using policies::GraphOp;
namespace obs = harness::obs;

// onnx.proto enums and field numbers used below
constexpr int kFloat = 1, kInt64 = 7;  // TensorProto.DataType
constexpr int kAttrFloat = 1, kAttrInt = 2;       // AttributeProto.AttributeType

struct Attr {
  std::string name;
  bool is_float = false;
  double value = 0;
};

class OnnxGraph {
 public:
  std::string node(const std::string& op, const std::vector<std::string>& in,
                   const std::vector<Attr>& attrs = {}, std::string out = "") {
    if (out.empty()) out = fresh_name('v');
    ProtoWriter n;
    for (const auto& i : in) n.bytes(1, i);
    n.bytes(2, out);
    n.bytes(3, op + "_" + out);
    n.bytes(4, op);
    for (const auto& a : attrs) {
      ProtoWriter p;
      p.bytes(1, a.name);
      if (a.is_float) {
        p.f32(2, static_cast<float>(a.value));
        p.varint(20, kAttrFloat);
      } else {
        p.varint(3, static_cast<std::int64_t>(a.value));
        p.varint(20, kAttrInt);
      }
      n.message(5, p);
    }
    graph_.message(1, n);
    return out;
  }
  // a float initializer of the given shape (row-major values)
  std::string floats(const std::vector<float>& v, const std::vector<std::int64_t>& dims) {
    for (float x : v)
      if (!std::isfinite(x)) throw std::invalid_argument("onnx export: non-finite weight");
    std::string raw(v.size() * 4, '\0');
    std::memcpy(raw.data(), v.data(), raw.size());
    return initializer(kFloat, raw, dims);
  }
  std::string ints(const std::vector<std::int64_t>& v, const std::vector<std::int64_t>& dims) {
    std::string raw(v.size() * 8, '\0');
    std::memcpy(raw.data(), v.data(), raw.size());
    return initializer(kInt64, raw, dims);
  }
  std::string vec(const Eigen::VectorXf& v) {
    return floats(std::vector<float>(v.data(), v.data() + v.size()), {v.size()});
  }
  std::string gather_cols(const std::string& x, const std::vector<int>& cols) {
    std::vector<std::int64_t> idx(cols.begin(), cols.end());
    return node("Gather", {x, ints(idx, {static_cast<std::int64_t>(idx.size())})}, {{"axis", false, 1}});
  }
  // ValueInfoProto of a float [batch, width] tensor
  void io(int field, const std::string& name, int width) {
    ProtoWriter batch, w, shape, tensor, type, vi;
    batch.bytes(2, "batch");
    w.varint(1, width);
    shape.message(1, batch);
    shape.message(1, w);
    tensor.varint(1, kFloat);
    tensor.message(2, shape);
    type.message(1, tensor);
    vi.bytes(1, name);
    vi.message(2, type);
    graph_.message(field, vi);
  }
  ProtoWriter& proto() { return graph_; }

 private:
  std::string initializer(int type, const std::string& raw, const std::vector<std::int64_t>& dims) {
    const std::string name = fresh_name('c');
    ProtoWriter t;
    t.packed(1, dims);
    t.varint(2, type);
    t.bytes(8, name);
    t.bytes(9, raw);
    graph_.message(5, t);
    return name;
  }
  // v<k> for values, c<k> for constants (appended, not "c" + ...: GCC 12 warns falsely)
  std::string fresh_name(char kind) {
    std::string s(1, kind);
    s += std::to_string(next_++);
    return s;
  }
  ProtoWriter graph_;
  int next_ = 0;
};

}  // namespace

std::string onnx_model(const Graph& g, const ExportMeta& meta) {
  if (g.size(0) != obs::kActorDim || g.size(g.output()) != obs::kActionDim)
    throw std::invalid_argument("onnx export: the graph maps " + std::to_string(g.size(0)) +
                                " to " + std::to_string(g.size(g.output())) + " values");
  OnnxGraph og;
  const auto& nodes = g.nodes();
  std::vector<std::string> name(nodes.size());
  name[0] = "obs";
  std::string task_mask[harness::kTaskCount];
  std::string reflected;
  for (size_t k = 1; k < nodes.size(); ++k) {
    const GraphNode& n = nodes[k];
    const auto arg = [&](size_t i) { return name[static_cast<size_t>(n.args[i])]; };
    switch (n.op) {
      case GraphOp::input: throw std::logic_error("onnx export: second input node");
      case GraphOp::gather: name[k] = og.gather_cols(arg(0), n.index); break;
      case GraphOp::concat: {
        std::vector<std::string> parts;
        for (size_t i = 0; i < n.args.size(); ++i) parts.push_back(arg(i));
        name[k] = og.node("Concat", parts, {{"axis", false, 1}});
        break;
      }
      case GraphOp::dense: {
        // Gemm with transB: W stays out × in, written row-major
        std::vector<float> w;
        w.reserve(static_cast<size_t>(n.w.size()));
        for (Eigen::Index i = 0; i < n.w.rows(); ++i)
          for (Eigen::Index j = 0; j < n.w.cols(); ++j) w.push_back(n.w(i, j));
        name[k] = og.node("Gemm", {arg(0), og.floats(w, {n.w.rows(), n.w.cols()}), og.vec(n.b)},
                          {{"transB", false, 1}});
        break;
      }
      case GraphOp::affine:
        name[k] = og.node("Mul", {og.node("Add", {arg(0), og.vec(n.offset)}), og.vec(n.scale)});
        break;
      case GraphOp::elu: name[k] = og.node("Elu", {arg(0)}, {{"alpha", true, 1.0}}); break;
      case GraphOp::tanh: name[k] = og.node("Tanh", {arg(0)}); break;
      case GraphOp::sigmoid: name[k] = og.node("Sigmoid", {arg(0)}); break;
      case GraphOp::sqrt: name[k] = og.node("Sqrt", {arg(0)}); break;
      case GraphOp::add: name[k] = og.node("Add", {arg(0), arg(1)}); break;
      case GraphOp::mul: name[k] = og.node("Mul", {arg(0), arg(1)}); break;
      case GraphOp::select_task: {
        if (task_mask[0].empty()) {
          // mask_t = (argmax of the one-hot == t) as float [batch, 1]; ArgMax takes the first
          // maximum, as graph_task() does
          std::vector<int> onehot;
          for (int t = 0; t < harness::kTaskCount; ++t) onehot.push_back(obs::kCmd + t);
          const std::string am = og.node("ArgMax", {og.gather_cols("obs", onehot)},
                                         {{"axis", false, 1}, {"keepdims", false, 1}});
          for (int t = 0; t < harness::kTaskCount; ++t)
            task_mask[t] = og.node("Cast", {og.node("Equal", {am, og.ints({t}, {1})})},
                                   {{"to", false, kFloat}});
        }
        std::string sum;
        for (size_t t = 0; t < n.args.size(); ++t) {
          const std::string term = og.node("Mul", {task_mask[t], arg(t)});
          sum = sum.empty() ? term : og.node("Add", {sum, term});
        }
        name[k] = sum;
        break;
      }
      case GraphOp::mirror: {
        if (reflected.empty()) {
          const auto col = [&](int c) { return og.gather_cols("obs", {c}); };
          const std::string half = og.floats({0.5f}, {1}), zero = og.floats({0.0f}, {1});
          const std::string odd = og.node(
              "Or", {og.node("Greater", {col(obs::kCmd + static_cast<int>(harness::Task::roll)), half}),
                     og.node("Greater", {col(obs::kCmd + static_cast<int>(harness::Task::rotate)), half})});
          const std::string neg = og.node("Less", {col(obs::kCmdScalar), zero});
          reflected = og.node("Cast", {og.node("And", {odd, neg})}, {{"to", false, kFloat}});
        }
        // factor = 1 + f (sign − 1): exactly 1 or the sign, since f is 0 or 1
        const Eigen::VectorXf sm1 = n.scale.array() - 1.0f;
        const std::string factor =
            og.node("Add", {og.node("Mul", {reflected, og.vec(sm1)}), og.floats({1.0f}, {1})});
        name[k] = og.node("Mul", {arg(0), factor});
        break;
      }
    }
  }
  const std::string out = name[static_cast<size_t>(g.output())];
  og.node("Identity", {out}, {}, "mean");
  const float fh = static_cast<float>(0.5 * meta.f_max_total_n);
  const float w = static_cast<float>(meta.omega_max_rad_s);
  const std::string clipped =
      og.node("Clip", {out, og.floats({-1.0f}, {}), og.floats({1.0f}, {})});
  og.node("Mul", {og.node("Add", {clipped, og.floats({1, 0, 0, 0}, {4})}), og.floats({fh, w, w, w}, {4})},
          {}, "ctbr");
  auto& gp = og.proto();
  gp.bytes(2, "gear_actor");
  gp.bytes(10, std::string(observation_doc()) + "\n" + action_doc());
  og.io(11, "obs", obs::kActorDim);
  og.io(12, "mean", obs::kActionDim);
  og.io(12, "ctbr", obs::kActionDim);

  ProtoWriter model;
  model.varint(1, kOnnxIrVersion);
  ProtoWriter opset;
  opset.bytes(1, "");
  opset.varint(2, kOnnxOpset);
  model.message(8, opset);
  model.bytes(2, "gear");
  model.bytes(3, meta.git_revision);
  model.bytes(6, "the " + meta.variant + " actor of gear, exported by gear export");
  model.message(7, gp);
  const auto prop = [&](const std::string& key, const std::string& value) {
    ProtoWriter p;
    p.bytes(1, key);
    p.bytes(2, value);
    model.message(14, p);
  };
  std::ostringstream num;
  num.precision(9);
  prop("variant", meta.variant);
  prop("policy_file", meta.policy_file);
  prop("policy_sha256", meta.policy_sha256);
  prop("git_revision", meta.git_revision);
  prop("airframe", meta.airframe);
  num << meta.f_max_total_n;
  prop("f_max_total_n", num.str());
  num.str("");
  num << meta.omega_max_rad_s;
  prop("omega_max_rad_s", num.str());
  prop("rate_hz", std::to_string(meta.rate_hz));
  prop("observation", observation_doc());
  prop("action", action_doc());
  return model.str();
}

}  // namespace gear::deploy
