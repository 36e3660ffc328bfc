// Dispatch folding: a workgroup count past the device's per-dimension limit (65535, Vulkan's
// minimum, which lavapipe and both device profiles report) is folded — a one-dimensional count
// into x * y (DispatchBuilder::foldedGroups), GEMM tiles along x into z (tiledGroups) — and the
// shader recombines the index. Each case plans more than 65535 groups, checks that the plan
// folded them, and runs on exact data against the C++ reference.
#include <doctest/doctest.h>

#include "ops/ops.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

using Build = std::function<void(check::CaseGraph&)>;

// The first dispatch of the case's first node as the executor would plan it on this device.
cogstereo::ops::KernelDispatch plannedDispatch(const Build& build) {
  check::CaseGraph plan(check::Fill::Exact);
  build(plan);
  const DeviceInfo& dev = context().device();
  const cogstereo::ops::PlanOptions o{&dev, dev.preferSharedMemory()};
  const auto k = cogstereo::ops::planNode(plan.graph, 0, o);
  REQUIRE(!k.dispatches.empty());
  return k.dispatches[0];
}

void runExact(const std::string& name, const Build& build) {
  const check::KernelCase kc{.name = name, .build = build, .fills = {check::Fill::Exact}};
  for (const check::CaseResult& r : check::runKernelCase(context(), kc)) {
    CAPTURE(r.label);
    CHECK_MESSAGE(r.passed, r.detail);
  }
}

}  // namespace

TEST_CASE("a one-dimensional dispatch past 65535 workgroups folds into y and runs") {
  // Depthwise 3x3 runs the direct conv kernel, one invocation per output texel, 64 to a
  // workgroup: 2 channel texels x 1024 x 2100 pixels need 67200 workgroups.
  const Shape x{1, 8, 1024, 2100};
  const auto build = [&](check::CaseGraph& cg) {
    const Conv2dParams p{.padH = 1, .padW = 1, .groups = 8};
    cg.output("y", cg.graph.conv2d(cg.input("x", x), cg.constant("w", {8, 1, 3, 3}), std::nullopt, p));
  };
  const auto d = plannedDispatch(build);
  CAPTURE(d.groups[0]);
  CHECK(d.groups[0] <= context().device().maxComputeWorkGroupCount[0]);
  CHECK(uint64_t{d.groups[0]} * d.groups[1] > 65535);
  runExact("depthwise 3x3, 1x8x1024x2100", build);
}

TEST_CASE("GEMM tiles past 65535 along x fold into z and run") {
  // A 1x1 conv is a GEMM over the pixels; lavapipe's tile holds 8 x 8 = 64 pixels, so 2048 x 2100
  // pixels need 67200 tiles.
  const Shape x{1, 4, 2048, 2100};
  const auto build = [&](check::CaseGraph& cg) {
    cg.output("y", cg.graph.conv2d(cg.input("x", x), cg.constant("w", {4, 4, 1, 1}), std::nullopt, {}));
  };
  const auto d = plannedDispatch(build);
  CAPTURE(d.groups[0]);
  CHECK(d.groups[0] <= context().device().maxComputeWorkGroupCount[0]);
  CHECK(uint64_t{d.groups[0]} * d.groups[2] > 65535);
  runExact("1x1 conv, 1x4x2048x2100", build);
}
