// Concatenation along channels. An output texel plane (4 channels over the whole image) whose
// lanes all come from one input at a texel-aligned offset is that input's plane unchanged (a
// last input's zero padding lanes become the output's), so it is a buffer copy, several times
// faster than a kernel on lavapipe. Only planes that mix inputs (channel counts not multiples
// of 4) go through the gather kernel (shaders/concat.comp), so each texel has one writer.
#include <algorithm>
#include <array>

#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
// The gather kernel over output texels [first, first + count).
KernelDispatch gatherDispatch(const Graph& graph, const Graph::Node& node, const PlanOptions& options, int64_t first,
                              int64_t count) {
  const Shape out = graph.tensors()[node.output].shape;
  const size_t inputs = node.inputs.size();
  DispatchBuilder d(vk::Shader::concat, node.name);
  // Unused input slots are bound to input 0 so the layout stays fixed; no channel maps to them.
  std::array<int32_t, Graph::kConcatMaxInputs> ends{}, inC4{};
  int32_t end = 0;
  for (size_t k = 0; k < Graph::kConcatMaxInputs; ++k) {
    const int id = node.inputs[k < inputs ? k : 0];
    const Shape s = graph.tensors()[id].shape;
    if (k < inputs) end += static_cast<int32_t>(s.c);
    ends[k] = end;  // input k starts at end k-1
    inC4[k] = static_cast<int32_t>(channels4(s));
    d.read(tensor(id));
  }
  return d.write(tensor(node.output))
      .push({{"plane", out.d * out.h * out.w}, {"c4", channels4(out)}, {"first", first}})
      .push("end", ends)
      .push("inC4", inC4)
      .texelBlocks(count, *options.device)
      .build();
}
}  // namespace

NodeKernels planConcat(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape out = graph.tensors()[node.output].shape;
  const size_t count = node.inputs.size();
  if (count > Graph::kConcatMaxInputs)
    throw Error(ErrorKind::Unsupported, node.name + ": " + std::to_string(count) +
                                            " inputs; the kernel takes at most " +
                                            std::to_string(Graph::kConcatMaxInputs));

  std::vector<int64_t> start(count + 1, 0);  // first output channel of each input
  for (size_t k = 0; k < count; ++k) start[k + 1] = start[k] + graph.tensors()[node.inputs[k]].shape.c;
  auto sourceOf = [&](int64_t c4) -> int {  // the input a plane is a copy of, or -1 when it mixes inputs
    const int64_t c0 = 4 * c4, last = std::min(c0 + 3, out.c - 1);
    size_t k = 0;
    while (start[k + 1] <= c0) ++k;
    return (c0 - start[k]) % 4 == 0 && last < start[k + 1] ? static_cast<int>(k) : -1;
  };
  const int64_t outC4 = channels4(out), planeTexels = out.d * out.h * out.w;
  const uint64_t planeBytes = static_cast<uint64_t>(planeTexels) * 16;

  NodeKernels k;  // copies: no FLOPs
  for (int64_t n = 0; n < out.n; ++n)
    for (int64_t c4 = 0; c4 < outC4;) {
      const int src = sourceOf(c4);
      int64_t end = c4 + 1;  // a run of planes treated alike
      if (src >= 0) {
        while (end < outC4 && sourceOf(end) == src) ++end;
        const int id = node.inputs[src];
        const int64_t inC4 = channels4(graph.tensors()[id].shape), local4 = (4 * c4 - start[src]) / 4;
        const uint64_t bytes = static_cast<uint64_t>(end - c4) * planeBytes;
        KernelDispatch d;
        d.copy = true;
        d.bindings = {
            {KernelBinding::Source::Tensor, id, false, static_cast<uint64_t>(n * inC4 + local4) * planeBytes, bytes},
            {KernelBinding::Source::Tensor, node.output, true, static_cast<uint64_t>(n * outC4 + c4) * planeBytes,
             bytes}};
        k.dispatches.push_back(std::move(d));
      } else {
        while (end < outC4 && sourceOf(end) < 0) ++end;
        k.dispatches.push_back(
            gatherDispatch(graph, node, options, (n * outC4 + c4) * planeTexels, (end - c4) * planeTexels));
      }
      c4 = end;
    }
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::concat(const std::vector<TensorRef>& inputs, const std::string& name) {
  const std::string n = nodeName(name, "concat");
  if (inputs.empty()) throw Error(ErrorKind::InvalidArgument, n + ": concat needs at least one input");
  const Shape first = checked(inputs[0], n).shape;
  Shape out = first;
  out.c = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const Shape s = checked(inputs[i], n).shape;
    if (s.n != first.n || s.h != first.h || s.w != first.w || s.d != first.d)
      throw Error(ErrorKind::InvalidArgument, n + ": input " + std::to_string(i) + " is " + s.str() +
                                                  "; every input must have input 0's N, H, W and depth (" +
                                                  first.str() + ")");
    out.c += s.c;
  }
  if (inputs.size() > kConcatMaxInputs) {
    const std::vector<TensorRef> head(inputs.begin(), inputs.begin() + kConcatMaxInputs);
    std::vector<TensorRef> rest = {concat(head, n + ".head")};
    rest.insert(rest.end(), inputs.begin() + kConcatMaxInputs, inputs.end());
    return concat(rest, n);
  }
  std::vector<int> ids;
  for (TensorRef t : inputs) ids.push_back(t.id);
  return addNode(n, std::move(ids), ConcatAttrs{}, out);
}

}  // namespace cogstereo
