// Fused multi-head attention (shaders/attention.comp): shape inference and the kernel plan.
#include <algorithm>
#include <cmath>

#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
Shape inferAttentionShape(const std::string& node, const Shape& q, const Shape& k, const Shape& v,
                          const AttentionParams& p) {
  auto fail = [&](const std::string& why) { throw Error(ErrorKind::InvalidArgument, node + ": " + why); };
  if (p.heads < 1 || p.dim < 1 || p.dim % p.heads)
    fail("dim " + std::to_string(p.dim) + " must be a positive multiple of heads " + std::to_string(p.heads));
  if (p.dim % 4 || p.qOffset % 4 || p.kOffset % 4 || p.vOffset % 4 || p.qOffset < 0 || p.kOffset < 0 || p.vOffset < 0)
    fail("dim and channel offsets must be non-negative multiples of 4");
  if (q.h != 1 || k.h != 1 || v.h != 1) fail("q, k, v must be token matrices {B, C, 1, N}");
  if (q.n != k.n || q.n != v.n) fail("q, k, v batch sizes differ: " + q.str() + ", " + k.str() + ", " + v.str());
  if (k.w != v.w) fail("k has " + std::to_string(k.w) + " tokens but v has " + std::to_string(v.w));
  if (p.qOffset + p.dim > q.c || p.kOffset + p.dim > k.c || p.vOffset + p.dim > v.c)
    fail("channels [offset, offset + " + std::to_string(p.dim) + ") exceed q " + q.str() + ", k " + k.str() + " or v " +
         v.str());
  return {q.n, p.dim, 1, q.w};
}

// Keys per online-softmax step. With 4, the score block, its exponentials and the rescaled
// output stay cheap; 8 spills more and measured 10-15% slower on lavapipe, 2 pays too many
// rescales (bench/kernel_bench.cpp, DAv2-S and UG-SCA shapes).
constexpr uint32_t kKeysPerBlock = 4;

struct QueryBlock {
  uint32_t lanes;    // workgroup x
  uint32_t queries;  // per invocation
};

QueryBlock queryBlock(const DeviceInfo& dev, int headDim, bool shared) {
  // lavapipe runs x in 8 SIMD lanes (a 4-wide x halves throughput). Each invocation holds queries x
  // headDim / 4 texels of q and as many of output: 16 queries gave the best rate (75-80
  // GFLOPS against 66 for 8 x 8 keys) but at head dim 128 its JIT takes ~21 s instead of ~5 s
  // for 8 queries (~10% slower), so the arrays are capped at 256 texels each.
  if (dev.isCpu()) return {8, headDim <= 64 ? 16u : 8u};
  // GPUs: 64-invocation workgroups and few registers per invocation (not tuned on hardware).
  // With keys and values in shared memory one query each, so that DAv2-S at 518 px (1370 tokens,
  // 6 heads) fills 132 workgroups, not 66; q and the output then hold 2 x headDim floats.
  return {64, shared ? 1u : 2u};
}

// Keys per shared tile: 32, or fewer so that the K and V tiles fit the device's shared memory
// (16 KiB, Vulkan's minimum, takes 16 keys at head dim 128).
uint32_t keysPerTile(const DeviceInfo& dev, int headDim) {
  const uint32_t bytesPerKey = 2 * 4 * static_cast<uint32_t>(headDim);
  return std::min<uint32_t>(32, dev.maxComputeSharedMemorySize / bytesPerKey / kKeysPerBlock * kKeysPerBlock);
}

void checkTexels(const std::string& node, const char* what, const Shape& s) {
  if (packedTexels(s) > INT32_MAX)
    throw Error(ErrorKind::Unsupported, node + ": " + what + " " + s.str() + " has " + std::to_string(packedTexels(s)) +
                                            " texels; the kernel indexes with 32 bits (at most 2^31 - 1)");
}

}  // namespace

NodeKernels planAttention(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const AttentionParams& p = std::get<AttentionAttrs>(node.attrs).params;
  const Shape q = graph.tensors()[node.inputs[0]].shape;
  const Shape k = graph.tensors()[node.inputs[1]].shape;
  const Shape v = graph.tensors()[node.inputs[2]].shape;
  const Shape out = graph.tensors()[node.output].shape;
  checkTexels(node.name, "q", q);
  checkTexels(node.name, "k", k);
  checkTexels(node.name, "v", v);
  checkTexels(node.name, "output", out);
  const int headDim = p.dim / p.heads;
  // The head dim sizes the register arrays, so it is a compile-time constant of the shader.
  if (headDim % 4 || headDim > 128)
    throw Error(ErrorKind::Unsupported, node.name + ": head dim " + std::to_string(headDim) + " (dim " +
                                            std::to_string(p.dim) + " / " + std::to_string(p.heads) +
                                            " heads); the kernel supports multiples of 4 up to 128");
  const DeviceInfo& dev = *options.device;
  const bool shared = options.useSharedMemory;
  const QueryBlock block = queryBlock(dev, headDim, shared);
  const float scale = p.scale != 0.0f ? p.scale : 1.0f / std::sqrt(static_cast<float>(headDim));

  NodeKernels kernels;
  const int64_t queryBlocks = ceilDiv(q.w, block.lanes * block.queries);
  const int64_t batchHeads = q.n * p.heads;
  if (batchHeads > dev.maxComputeWorkGroupCount[2])
    throw Error(ErrorKind::Unsupported, node.name + ": batch x heads = " + std::to_string(batchHeads) +
                                            " exceeds the device's z workgroup limit " +
                                            std::to_string(dev.maxComputeWorkGroupCount[2]));
  // q k^T and the weighted sum of v: 2 multiply-adds per (query, key, channel).
  kernels.flops = 4.0 * static_cast<double>(q.n) * static_cast<double>(q.w) * static_cast<double>(k.w) * p.dim;
  const int64_t parts = dispatchParts(kernels.flops * 1e-9, queryBlocks, options);
  for (int64_t part = 0; part < parts; ++part) {
    const int64_t first = queryBlocks * part / parts, end = queryBlocks * (part + 1) / parts;
    kernels.dispatches.push_back(
        DispatchBuilder(vk::Shader::attention, node.name)
            .spec({{"local_size_x", block.lanes},
                   {"TQ", block.queries},
                   {"KB", kKeysPerBlock},
                   {"DH4", headDim / 4},
                   {"USE_SHARED", shared},
                   {"KT", keysPerTile(dev, headDim)}})
            .push({{"nq", q.w},
                   {"nk", k.w},
                   {"heads", p.heads},
                   {"qC4", channels4(q)},
                   {"kC4", channels4(k)},
                   {"vC4", channels4(v)},
                   {"q4", p.qOffset / 4},
                   {"k4", p.kOffset / 4},
                   {"v4", p.vOffset / 4},
                   {"outC4", p.dim / 4},
                   {"scale", scale},
                   {"blockBase", first},
                   {"blockEnd", end}})
            .read(tensor(node.inputs[0]))
            .read(tensor(node.inputs[1]))
            .read(tensor(node.inputs[2]))
            .write(tensor(node.output))
            .foldedGroups(static_cast<uint64_t>(end - first), dev, static_cast<uint32_t>(batchHeads))
            .build());
  }
  return kernels;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::attention(TensorRef q, TensorRef k, TensorRef v, AttentionParams params, const std::string& name) {
  const std::string n = nodeName(name, "attention");
  const Shape s = ops::inferAttentionShape(n, checked(q, n).shape, checked(k, n).shape, checked(v, n).shape, params);
  if (params.scale == 0.0f) params.scale = 1.0f / std::sqrt(static_cast<float>(params.dim / params.heads));
  return addNode(n, {q.id, k.id, v.id}, AttentionAttrs{params}, s);
}

}  // namespace cogstereo
