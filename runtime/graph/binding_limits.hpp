#pragma once
// The device's per-binding limits, over the planned kernels before the activation memory
// exists: each dispatch's read path is chosen to fit them, then a tensor too large for one
// binding, or a workgroup too large for the device, fails fast, with an error naming the node,
// the tensor or shader and the limit, and nothing large has been allocated.
#include <vector>

#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"
#include "graph/constant_pool.hpp"
#include "graph/precision_plan.hpp"
#include "ops/ops.hpp"

namespace cogstereo::graph {

// Texel-buffer reads unless the policy asks for storage buffers, or (Auto) a texel binding of
// the dispatch exceeds maxTexelBufferElements: then the shader's storage-read variant.
void chooseTensorReads(const Graph& graph, std::vector<ops::NodeKernels>& kernels, const ConstantPool& constants,
                       const PrecisionPlan& precision, const DeviceInfo& device, TensorReads policy);

void checkBindingLimits(const Graph& graph, const std::vector<ops::NodeKernels>& kernels, const ConstantPool& constants,
                        const PrecisionPlan& precision, const DeviceInfo& device);

}  // namespace cogstereo::graph
