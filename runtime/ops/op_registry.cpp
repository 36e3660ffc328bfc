// Dispatches a node to its op's planner or CPU reference, through tables made from the op list.
#include <algorithm>
#include <cmath>
#include <iterator>

#include "cogstereo/error.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

namespace {
using PlanFn = NodeKernels (*)(const Graph&, const Graph::Node&, const PlanOptions&);
using ReferenceFn = HostTensor (*)(const ReferenceNode&);
#define COGSTEREO_OP_PLAN(Kind, name, volumes) &plan##Kind,
#define COGSTEREO_OP_REFERENCE(Kind, name, volumes) &reference##Kind##Node,
constexpr PlanFn kPlanners[] = {COGSTEREO_OPS(COGSTEREO_OP_PLAN)};
constexpr ReferenceFn kReferences[] = {COGSTEREO_OPS(COGSTEREO_OP_REFERENCE)};
#undef COGSTEREO_OP_PLAN
#undef COGSTEREO_OP_REFERENCE
static_assert(std::size(kPlanners) == kOpCount && std::size(kReferences) == kOpCount);
}  // namespace

PreparedBlob preparedValue(std::vector<float> data) {
  return {"", [d = std::move(data)]() mutable { return std::move(d); }};
}

int64_t dispatchParts(double gflop, int64_t tiles, const PlanOptions& options) {
  if (!(options.maxDispatchGflop > 0.0) || gflop <= options.maxDispatchGflop) return 1;
  return std::clamp<int64_t>(static_cast<int64_t>(std::ceil(gflop / options.maxDispatchGflop)), 1, tiles);
}

NodeKernels planNode(const Graph& graph, int node, const PlanOptions& options) {
  const Graph::Node& n = graph.nodes()[node];
  // Shaders index texels with 32-bit ints, so every tensor a kernel reads or writes must fit.
  for (int id : n.inputs) {
    const auto& t = graph.tensors()[id];
    if (t.kind != TensorKind::Constant) checkIndexRange(n.name, "input '" + t.name + "'", packedTexels(t.shape));
  }
  checkIndexRange(n.name, "output", packedTexels(graph.tensors()[n.output].shape));
  return kPlanners[static_cast<size_t>(n.op)](graph, n, options);
}

std::map<std::string, HostTensor> referenceRun(const Graph& graph, const std::map<std::string, HostTensor>& inputs) {
  std::vector<HostTensor> values(graph.tensors().size());
  for (size_t i = 0; i < graph.tensors().size(); ++i) {
    const auto& t = graph.tensors()[i];
    if (t.kind == TensorKind::Input) {
      auto it = inputs.find(t.name);
      if (it == inputs.end()) throw Error(ErrorKind::InvalidArgument, "input '" + t.name + "' was not given");
      values[i] = it->second;
    } else if (t.kind == TensorKind::Constant) {
      values[i] = graph.constants().at(static_cast<int>(i));
    }
  }
  for (const Graph::Node& n : graph.nodes())
    values[n.output] = kReferences[static_cast<size_t>(n.op)]({graph, n, values});
  std::map<std::string, HostTensor> out;
  for (const auto& [name, id] : graph.outputs()) out[name] = values[id];
  return out;
}

}  // namespace cogstereo::ops
