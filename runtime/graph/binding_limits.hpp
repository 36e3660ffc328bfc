#pragma once
// The device's per-binding limits, checked over the planned kernels before the activation
// memory exists: a tensor too large for one binding then fails fast, with an error naming the
// node, the tensor and the limit, and nothing large has been allocated.
#include <vector>

#include "cogstereo/context.hpp"
#include "cogstereo/graph.hpp"
#include "graph/constant_pool.hpp"
#include "ops/ops.hpp"

namespace cogstereo::graph {

void checkBindingLimits(const Graph& graph, const std::vector<ops::NodeKernels>& kernels, const ConstantPool& constants,
                        const DeviceInfo& device);

}  // namespace cogstereo::graph
