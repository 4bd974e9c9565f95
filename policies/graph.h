// The actor as an inference graph over one observation column: what `gear export` turns
// into C and ONNX (deploy/). Every network traces its forward pass into these few
// elementwise and linear ops, with its weights copied in, so an exporter needs to know
// the ops and nothing of the architectures; run() is the reference interpreter the
// exporters and the networks are both tested against.
//
// Node 0 is always the raw actor observation (harness/observation.h); the two
// data-dependent ops read it: select_task (the active task's candidate, by the one-hot)
// and mirror (the reflection canonicalisation's condition, policies/agent.h).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

namespace gear::policies {

enum class GraphOp {
  input,        // the raw observation (node 0 only)
  gather,       // y[i] = a[index[i]]
  concat,       // y = [args...]
  dense,        // y = w a + b, w is size × |a|
  affine,       // y = (a + offset) ⊙ scale, elementwise constants
  elu,          // y = a > 0 ? a : exp(a) − 1
  tanh,         //
  sigmoid,      // y = 1 / (1 + exp(−a))
  sqrt,         //
  add,          // y = a + b
  mul,          // y = a ⊙ b
  select_task,  // y = args[task], task = argmax of the observation's one-hot
  mirror,       // y = reflected(observation) ? a ⊙ scale : a
};
const char* graph_op_name(GraphOp op);

struct GraphNode {
  GraphOp op = GraphOp::input;
  std::vector<int> args;   // earlier nodes
  int size = 0;            // output length
  std::vector<int> index;  // gather
  Eigen::MatrixXf w;       // dense
  Eigen::VectorXf b;       // dense bias
  Eigen::VectorXf offset;  // affine
  Eigen::VectorXf scale;   // affine; mirror: the ±1 signs
};

class Graph {
 public:
  explicit Graph(int input_size);
  int gather(int a, std::vector<int> index);
  int rows(int a, int first, int count);  // gather of a contiguous range
  int concat(std::vector<int> parts);
  int dense(int a, Eigen::MatrixXf w, Eigen::VectorXf b);
  int affine(int a, Eigen::VectorXf offset, Eigen::VectorXf scale);
  int affine(int a, float offset, float scale);  // the same constants on every element
  int unary(GraphOp op, int a);                   // elu, tanh, sigmoid, sqrt
  int add(int a, int b);
  int mul(int a, int b);
  int select_task(std::vector<int> candidates);   // one per task, equal sizes
  int mirror(int a, Eigen::VectorXf signs);

  const std::vector<GraphNode>& nodes() const { return nodes_; }
  int size(int node) const { return nodes_.at(static_cast<size_t>(node)).size; }
  int output() const { return output_; }
  void set_output(int node);
  long long weight_count() const;  // floats held by dense, affine and mirror nodes

  // reference interpreter: the output for one raw observation
  Eigen::VectorXf run(const Eigen::Ref<const Eigen::VectorXf>& obs) const;

 private:
  int push(GraphNode n);
  std::vector<GraphNode> nodes_;
  int output_ = 0;
};

// the task index (argmax of the one-hot) and the mirror condition of a raw observation,
// shared by run() and checked against policies/agent.cpp by the tests
int graph_task(const float* obs);
bool graph_reflected(const float* obs);

}  // namespace gear::policies
