// Inference graph builder and reference interpreter (see graph.h).
#include "policies/graph.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "harness/command.h"
#include "harness/observation.h"

namespace gear::policies {

namespace obs = harness::obs;

const char* graph_op_name(GraphOp op) {
  switch (op) {
    case GraphOp::input: return "input";
    case GraphOp::gather: return "gather";
    case GraphOp::concat: return "concat";
    case GraphOp::dense: return "dense";
    case GraphOp::affine: return "affine";
    case GraphOp::elu: return "elu";
    case GraphOp::tanh: return "tanh";
    case GraphOp::sigmoid: return "sigmoid";
    case GraphOp::sqrt: return "sqrt";
    case GraphOp::add: return "add";
    case GraphOp::mul: return "mul";
    case GraphOp::select_task: return "select_task";
    case GraphOp::mirror: return "mirror";
  }
  return "?";
}

int graph_task(const float* o) {
  int k = 0;
  for (int i = 1; i < harness::kTaskCount; ++i)
    if (o[obs::kCmd + i] > o[obs::kCmd + k]) k = i;
  return k;
}

bool graph_reflected(const float* o) {
  const int roll = obs::kCmd + static_cast<int>(harness::Task::roll);
  const int rotate = obs::kCmd + static_cast<int>(harness::Task::rotate);
  return (o[roll] > 0.5f || o[rotate] > 0.5f) && o[obs::kCmdScalar] < 0.0f;
}

Graph::Graph(int input_size) {
  if (input_size <= 0) throw std::invalid_argument("Graph: input size must be positive");
  GraphNode n;
  n.size = input_size;
  nodes_.push_back(std::move(n));
}

int Graph::push(GraphNode n) {
  for (int a : n.args)
    if (a < 0 || a >= static_cast<int>(nodes_.size()))
      throw std::invalid_argument(std::string("Graph: ") + graph_op_name(n.op) +
                                  " refers to node " + std::to_string(a) + " of " +
                                  std::to_string(nodes_.size()));
  if (n.size <= 0)
    throw std::invalid_argument(std::string("Graph: ") + graph_op_name(n.op) + " has no output");
  nodes_.push_back(std::move(n));
  output_ = static_cast<int>(nodes_.size()) - 1;
  return output_;
}

int Graph::gather(int a, std::vector<int> index) {
  for (int i : index)
    if (i < 0 || i >= size(a))
      throw std::invalid_argument("Graph: gather index " + std::to_string(i) + " outside [0, " +
                                  std::to_string(size(a)) + ")");
  GraphNode n;
  n.op = GraphOp::gather;
  n.args = {a};
  n.size = static_cast<int>(index.size());
  n.index = std::move(index);
  return push(std::move(n));
}

int Graph::rows(int a, int first, int count) {
  std::vector<int> index(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) index[static_cast<size_t>(i)] = first + i;
  return gather(a, std::move(index));
}

int Graph::concat(std::vector<int> parts) {
  GraphNode n;
  n.op = GraphOp::concat;
  for (int p : parts) n.size += size(p);
  n.args = std::move(parts);
  return push(std::move(n));
}

int Graph::dense(int a, Eigen::MatrixXf w, Eigen::VectorXf b) {
  if (w.cols() != size(a) || b.size() != w.rows())
    throw std::invalid_argument("Graph: dense " + std::to_string(w.rows()) + "x" +
                                std::to_string(w.cols()) + " on an input of " +
                                std::to_string(size(a)));
  GraphNode n;
  n.op = GraphOp::dense;
  n.args = {a};
  n.size = static_cast<int>(w.rows());
  n.w = std::move(w);
  n.b = std::move(b);
  return push(std::move(n));
}

int Graph::affine(int a, Eigen::VectorXf offset, Eigen::VectorXf scale) {
  if (offset.size() != size(a) || scale.size() != size(a))
    throw std::invalid_argument("Graph: affine constants do not match the input size");
  GraphNode n;
  n.op = GraphOp::affine;
  n.args = {a};
  n.size = size(a);
  n.offset = std::move(offset);
  n.scale = std::move(scale);
  return push(std::move(n));
}

int Graph::affine(int a, float offset, float scale) {
  return affine(a, Eigen::VectorXf::Constant(size(a), offset),
                Eigen::VectorXf::Constant(size(a), scale));
}

int Graph::unary(GraphOp op, int a) {
  if (op != GraphOp::elu && op != GraphOp::tanh && op != GraphOp::sigmoid && op != GraphOp::sqrt)
    throw std::invalid_argument(std::string("Graph: ") + graph_op_name(op) + " is not unary");
  GraphNode n;
  n.op = op;
  n.args = {a};
  n.size = size(a);
  return push(std::move(n));
}

int Graph::add(int a, int b) {
  if (size(a) != size(b)) throw std::invalid_argument("Graph: add of different sizes");
  GraphNode n;
  n.op = GraphOp::add;
  n.args = {a, b};
  n.size = size(a);
  return push(std::move(n));
}

int Graph::mul(int a, int b) {
  if (size(a) != size(b)) throw std::invalid_argument("Graph: mul of different sizes");
  GraphNode n;
  n.op = GraphOp::mul;
  n.args = {a, b};
  n.size = size(a);
  return push(std::move(n));
}

int Graph::select_task(std::vector<int> candidates) {
  if (static_cast<int>(candidates.size()) != harness::kTaskCount)
    throw std::invalid_argument("Graph: select_task needs one candidate per task");
  for (int c : candidates)
    if (size(c) != size(candidates[0]))
      throw std::invalid_argument("Graph: select_task candidates differ in size");
  GraphNode n;
  n.op = GraphOp::select_task;
  n.size = size(candidates[0]);
  n.args = std::move(candidates);
  return push(std::move(n));
}

int Graph::mirror(int a, Eigen::VectorXf signs) {
  if (signs.size() != size(a)) throw std::invalid_argument("Graph: mirror signs do not match");
  GraphNode n;
  n.op = GraphOp::mirror;
  n.args = {a};
  n.size = size(a);
  n.scale = std::move(signs);
  return push(std::move(n));
}

void Graph::set_output(int node) {
  if (node < 0 || node >= static_cast<int>(nodes_.size()))
    throw std::invalid_argument("Graph: output node out of range");
  output_ = node;
}

long long Graph::weight_count() const {
  long long n = 0;
  for (const auto& x : nodes_) n += x.w.size() + x.b.size() + x.offset.size() + x.scale.size();
  return n;
}

Eigen::VectorXf Graph::run(const Eigen::Ref<const Eigen::VectorXf>& obs_in) const {
  if (obs_in.size() != nodes_[0].size)
    throw std::invalid_argument("Graph::run: observation has " + std::to_string(obs_in.size()) +
                                " entries, expected " + std::to_string(nodes_[0].size));
  const Eigen::VectorXf o = obs_in;
  std::vector<Eigen::VectorXf> v(nodes_.size());
  v[0] = o;
  for (size_t k = 1; k < nodes_.size(); ++k) {
    const GraphNode& n = nodes_[k];
    const auto arg = [&](size_t i) -> const Eigen::VectorXf& {
      return v[static_cast<size_t>(n.args[i])];
    };
    Eigen::VectorXf& y = v[k];
    y.resize(n.size);
    switch (n.op) {
      case GraphOp::input: break;
      case GraphOp::gather:
        for (int i = 0; i < n.size; ++i) y(i) = arg(0)(n.index[static_cast<size_t>(i)]);
        break;
      case GraphOp::concat: {
        Eigen::Index r = 0;
        for (size_t i = 0; i < n.args.size(); ++i) {
          y.segment(r, arg(i).size()) = arg(i);
          r += arg(i).size();
        }
        break;
      }
      case GraphOp::dense: y = n.w * arg(0) + n.b; break;
      case GraphOp::affine: y = ((arg(0) + n.offset).array() * n.scale.array()).matrix(); break;
      case GraphOp::elu:
        y = arg(0).unaryExpr([](float x) { return x > 0 ? x : std::exp(x) - 1.0f; });
        break;
      case GraphOp::tanh: y = arg(0).array().tanh().matrix(); break;
      case GraphOp::sigmoid: y = (1.0f / (1.0f + (-arg(0).array()).exp())).matrix(); break;
      case GraphOp::sqrt: y = arg(0).array().sqrt().matrix(); break;
      case GraphOp::add: y = arg(0) + arg(1); break;
      case GraphOp::mul: y = (arg(0).array() * arg(1).array()).matrix(); break;
      case GraphOp::select_task: y = arg(static_cast<size_t>(graph_task(o.data()))); break;
      case GraphOp::mirror:
        y = graph_reflected(o.data()) ? (arg(0).array() * n.scale.array()).matrix() : arg(0);
        break;
    }
  }
  return v[static_cast<size_t>(output_)];
}

}  // namespace gear::policies
