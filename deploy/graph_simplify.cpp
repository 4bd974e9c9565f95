// Exact graph rewrites for the exporters (see graph_simplify.h). The rewrites edit a copy
// of the node list; the result is rebuilt through Graph's own builders, which check it
// again, keeping only the nodes the output depends on.
#include "deploy/graph_simplify.h"

#include <stdexcept>
#include <utility>
#include <vector>

namespace gear::deploy {
namespace {

using policies::Graph;
using policies::GraphNode;
using policies::GraphOp;

bool identity_affine(const GraphNode& n) {
  return n.op == GraphOp::affine && (n.offset.array() == 0.0f).all() &&
         (n.scale.array() == 1.0f).all();
}

// which nodes the output depends on
std::vector<bool> live(const std::vector<GraphNode>& nodes, int output) {
  std::vector<bool> on(nodes.size(), false);
  on[static_cast<size_t>(output)] = true;
  for (size_t k = nodes.size(); k-- > 1;)
    if (on[k])
      for (int a : nodes[k].args) on[static_cast<size_t>(a)] = true;
  on[0] = true;
  return on;
}

// the live nodes again, through the checking builders; old → new ids
Graph rebuild(const std::vector<GraphNode>& nodes, int output) {
  const std::vector<bool> on = live(nodes, output);
  Graph g(nodes[0].size);
  std::vector<int> id(nodes.size(), -1);
  id[0] = 0;
  for (size_t k = 1; k < nodes.size(); ++k) {
    if (!on[k]) continue;
    const GraphNode& n = nodes[k];
    std::vector<int> a;
    for (int x : n.args) a.push_back(id[static_cast<size_t>(x)]);
    int r = -1;
    switch (n.op) {
      case GraphOp::input: throw std::logic_error("simplify: second input node");
      case GraphOp::gather: r = g.gather(a[0], n.index); break;
      case GraphOp::concat: r = g.concat(a); break;
      case GraphOp::dense: r = g.dense(a[0], n.w, n.b); break;
      case GraphOp::affine: r = g.affine(a[0], n.offset, n.scale); break;
      case GraphOp::elu:
      case GraphOp::tanh:
      case GraphOp::sigmoid:
      case GraphOp::sqrt: r = g.unary(n.op, a[0]); break;
      case GraphOp::add: r = g.add(a[0], a[1]); break;
      case GraphOp::mul: r = g.mul(a[0], a[1]); break;
      case GraphOp::select_task: r = g.select_task(a); break;
      case GraphOp::mirror: r = g.mirror(a[0], n.scale); break;
    }
    id[k] = r;
  }
  g.set_output(id[static_cast<size_t>(output)]);
  return g;
}

}  // namespace

Graph simplify(const Graph& graph) {
  std::vector<GraphNode> nodes = graph.nodes();
  int output = graph.output();
  // identity affines: every reader reads the affine's input instead
  for (auto& n : nodes)
    for (int& a : n.args)
      while (identity_affine(nodes[static_cast<size_t>(a)])) a = nodes[static_cast<size_t>(a)].args[0];
  while (identity_affine(nodes[static_cast<size_t>(output)]))
    output = nodes[static_cast<size_t>(output)].args[0];
  // a gather of a gather reads the inner one's source directly (nodes are in order, so
  // the inner one is already collapsed)
  for (auto& n : nodes) {
    if (n.op != GraphOp::gather) continue;
    const GraphNode& inner = nodes[static_cast<size_t>(n.args[0])];
    if (inner.op != GraphOp::gather) continue;
    for (int& i : n.index) i = inner.index[static_cast<size_t>(i)];
    n.args = inner.args;
  }
  // a dense layer whose live readers are all gathers, reading no more rows in all than
  // it has: each gather becomes a dense layer of the rows it reads
  const std::vector<bool> on = live(nodes, output);
  std::vector<std::vector<size_t>> readers(nodes.size());
  for (size_t k = 1; k < nodes.size(); ++k)
    if (on[k])
      for (int a : nodes[k].args) readers[static_cast<size_t>(a)].push_back(k);
  for (size_t d = 1; d < nodes.size(); ++d) {
    if (!on[d] || nodes[d].op != GraphOp::dense || static_cast<int>(d) == output) continue;
    long long rows = 0;
    bool gathers_only = !readers[d].empty();
    for (size_t r : readers[d]) {
      gathers_only = gathers_only && nodes[r].op == GraphOp::gather;
      rows += nodes[r].size;
    }
    if (!gathers_only || rows > nodes[d].size) continue;
    for (size_t r : readers[d]) {
      GraphNode& g = nodes[r];
      const GraphNode& dense = nodes[d];
      Eigen::MatrixXf w(g.size, dense.w.cols());
      Eigen::VectorXf b(g.size);
      for (int i = 0; i < g.size; ++i) {
        w.row(i) = dense.w.row(g.index[static_cast<size_t>(i)]);
        b(i) = dense.b(g.index[static_cast<size_t>(i)]);
      }
      g.op = GraphOp::dense;
      g.args = dense.args;
      g.w = std::move(w);
      g.b = std::move(b);
      g.index.clear();
    }
  }
  return rebuild(nodes, output);
}

}  // namespace gear::deploy
