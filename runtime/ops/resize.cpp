// Resize (bilinear align_corners=True, nearest): the plan turns PyTorch's per-axis source
// indices and weights into a table the kernel reads (shaders/resize.comp).
#include <algorithm>
#include <numeric>

#include "cogstereo/error.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"
#include "ops/resize_taps.hpp"

namespace cogstereo::ops {

namespace {
// Texel (i0, i1, w0, w1) per output row, then per output column. Indices are exact in fp32
// (planResize keeps every extent below 2^24).
void appendTaps(std::vector<float>& table, int64_t in, int64_t out, ResizeMode mode) {
  for (const ResizeTap& t : resizeTaps(in, out, mode))
    table.insert(table.end(), {static_cast<float>(t.i0), static_cast<float>(t.i1), t.w0, t.w1});
}
}  // namespace

NodeKernels planResize(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const ResizeMode mode = std::get<ResizeAttrs>(node.attrs).mode;
  const Shape x = graph.tensors()[node.inputs[0]].shape;
  const Shape y = graph.tensors()[node.output].shape;
  for (int64_t extent : {x.h, x.w, y.h, y.w})
    if (extent >= (int64_t{1} << 24))
      throw Error(ErrorKind::Unsupported, node.name + ": extent " + std::to_string(extent) +
                                              " is too large for the fp32 tap table (at most 2^24 - 1)");

  NodeKernels k;
  std::vector<float> table;
  appendTaps(table, x.h, y.h, mode);
  appendTaps(table, x.w, y.w, mode);
  k.prepared.push_back(preparedValue(std::move(table)));

  // An output larger than one storage binding (DAv2-L's 1x128x518x686 head map is 173 MiB,
  // lavapipe binds 128 MiB) is written in slices of whole channel planes, each its own
  // dispatch and binding; slice starts keep the storage-offset alignment.
  const uint64_t planeBytes = static_cast<uint64_t>(y.h * y.w) * 16;
  const int64_t planes = y.n * channels4(y);
  const uint64_t align = options.device->offsetAlignment();
  const int64_t step = static_cast<int64_t>(align / std::gcd(planeBytes, align));  // planes per aligned start
  int64_t perSlice = static_cast<int64_t>(options.device->maxStorageBufferRange / planeBytes) / step * step;
  if (perSlice < 1)
    throw Error(ErrorKind::Unsupported, node.name + ": one output plane of " + std::to_string(planeBytes) +
                                            " bytes exceeds the device's storage binding limit");
  perSlice = std::min(perSlice, planes);
  for (int64_t first = 0; first < planes; first += perSlice) {
    const int64_t count = std::min(perSlice, planes - first);
    const int64_t total = count * y.h * y.w;
    KernelBinding out = tensor(node.output);
    if (count != planes) {
      out.byteOffset = static_cast<uint64_t>(first) * planeBytes;
      out.byteSize = static_cast<uint64_t>(count) * planeBytes;
    }
    k.dispatches.push_back(DispatchBuilder(vk::Shader::resize, node.name)
                               .spec({{"NEAREST", mode == ResizeMode::Nearest}})
                               .push({{"inH", x.h}, {"inW", x.w}, {"outH", y.h}, {"outW", y.w}, {"firstPlane", first}})
                               .read(tensor(node.inputs[0]))
                               .read(prepared(0))
                               .write(out)
                               .texelBlocks(total, *options.device)
                               .build());
  }
  // Bilinear: 6 multiplies and 3 adds per output element; nearest is a copy.
  k.flops = mode == ResizeMode::Nearest ? 0.0 : 9.0 * static_cast<double>(y.numel());
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::resize(TensorRef x, int64_t outH, int64_t outW, ResizeMode mode, const std::string& name) {
  const std::string n = nodeName(name, "resize");
  const Shape xs = checked(x, n).shape;
  if (outH < 1 || outW < 1)
    throw Error(ErrorKind::InvalidArgument,
                n + ": output size " + std::to_string(outH) + "x" + std::to_string(outW) + " must be at least 1x1");
  return addNode(n, {x.id}, ResizeAttrs{mode}, Shape{xs.n, xs.c, outH, outW});
}

}  // namespace cogstereo
