#pragma once
// Winograd F(4x4, 3x3) for 3x3 stride-1 pad-1 convolutions (conv2d_winograd.cpp).
#include <vector>

#include "ops/ops.hpp"

namespace cogstereo::ops {

// True for a 3x3, stride-1, pad-1, undilated, ungrouped layer that PlanOptions::winograd or,
// unset, the width rule sends to Winograd.
bool useWinograd(const Graph& graph, const Graph::Node& node, const PlanOptions& options);
// bias: cout4 texels, as the direct kernels take it.
NodeKernels planWinograd(const Graph& graph, const Graph::Node& node, std::vector<float> bias,
                         const PlanOptions& options);

}  // namespace cogstereo::ops
