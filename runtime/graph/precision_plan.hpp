#pragma once
// Which buffers hold fp16 texels under Precision::FP16, and the dispatches set to match.
//
// A buffer (an activation tensor, or a constant-pool blob: weights, a prepared layout) is fp16
// when every kernel binding that touches it may hold fp16 (ShaderInterface::halfCapable: the
// binding is a TENSOR_IN / TENSOR_OUT, not an _F32 one) and nothing pins it to fp32: a graph
// input or output (the host writes and reads fp32), Graph::keepFp32, PreparedBlob::keepFp32, a kernel binding only a
// byte range of it (the ranges are fp32 offsets), or a buffer copy to or from an fp32 buffer
// (a copy does not convert). A node's scratch buffers follow the same rule. Every binding of an
// fp16 buffer gets its NAME_HALF specialization constant set, and a copy's byte range is halved.
#include <vector>

#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"
#include "graph/constant_pool.hpp"
#include "ops/ops.hpp"

namespace cogstereo::graph {

struct PrecisionPlan {
  std::vector<bool> halfTensor;                // per graph tensor; constants: whether their blob is fp16
  std::vector<std::vector<bool>> halfScratch;  // per node, per scratch buffer (whose size is then halved)

  bool halfBinding(const Graph& graph, const ConstantPool& constants, int node, const ops::KernelBinding& b) const;
  // A tensor's bytes as stored: 16 a texel in fp32, 8 in fp16.
  uint64_t tensorBytes(const Graph& graph, int tensor) const;
};

// Decides, marks the constant pool's fp16 blobs (before it allocates) and sets the dispatches'
// precision constants. Throws Unsupported, naming the device, when FP16 is asked of a device
// that cannot read R16G16B16A16_SFLOAT texel buffers.
PrecisionPlan planPrecision(const Graph& graph, std::vector<ops::NodeKernels>& kernels, ConstantPool& constants,
                            Precision precision, const DeviceInfo& device);

// CompileOptions::fp16Arithmetic for the planned device: whether the GEMM convolutions run
// their fp16 twins (conv_gemm_f16 and the others). Throws InvalidArgument when it is asked for
// under Precision::FP32, Unsupported when the device lacks shaderFloat16 or this build lacks
// the twins.
bool fp16Arithmetic(const CompileOptions& options, const DeviceInfo& device);

}  // namespace cogstereo::graph
