#pragma once
// Kernel cases whose dispatches plan more than 65535 workgroups along one dimension (Vulkan's
// minimum per-dimension limit, which lavapipe and both device profiles report), so that the
// planner must fold them: a one-dimensional count into x * y (DispatchBuilder::foldedGroups),
// GEMM tiles along x into z (tiledGroups). Exact data only; each tensor is about 69 MB.
#include <vector>

#include "check/kernel_check.hpp"

namespace cogstereo::check {

// [0]: a depthwise 3x3 conv folding into y; [1]: a 1x1 conv (GEMM) folding into z.
std::vector<KernelCase> dispatchFoldingCases();

}  // namespace cogstereo::check
