#pragma once
// The two functions every op in COGSTEREO_OPS (cogstereo/op_list.hpp) defines:
//   plan<Kind>           in ops/<op>.cpp: the kernels a node of that op dispatches;
//   reference<Kind>Node  in ops/<op>_ref.cpp: its plain C++ result, for referenceRun.
// op_registry.cpp builds its tables from the same list, so an op that lacks either fails to link.
#include <variant>
#include <vector>

#include "ops/ops.hpp"

namespace cogstereo::ops {

// What the CPU reference of one node reads: the node, and every tensor's value computed so far.
struct ReferenceNode {
  const Graph& graph;
  const Graph::Node& node;
  const std::vector<HostTensor>& values;

  const HostTensor& in(size_t k) const { return values[node.inputs[k]]; }
  size_t inputCount() const { return node.inputs.size(); }
  const Shape& outShape() const { return graph.tensors()[node.output].shape; }
  template <class Attrs>
  const Attrs& attrs() const {
    return std::get<Attrs>(node.attrs);
  }
};

// Ops that one planner serves (pad and crop: planWindowCopy) define plan<Kind> as that planner.
#define COGSTEREO_PLAN_WITH(Kind, planner) \
  NodeKernels plan##Kind(const Graph& graph, const Graph::Node& node, const PlanOptions& options) { \
    return planner(graph, node, options); \
  }

#define COGSTEREO_OP_FUNCTIONS(Kind, name, volumes) \
  NodeKernels plan##Kind(const Graph& graph, const Graph::Node& node, const PlanOptions& options); \
  HostTensor reference##Kind##Node(const ReferenceNode& node);
COGSTEREO_OPS(COGSTEREO_OP_FUNCTIONS)
#undef COGSTEREO_OP_FUNCTIONS

}  // namespace cogstereo::ops
