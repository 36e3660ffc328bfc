// Dispatch folding (check/dispatch_folding_cases.hpp): each case plans more than 65535
// workgroups, the plan folds them within the device's per-dimension limit, and the case runs on
// exact data against the C++ reference.
#include <doctest/doctest.h>

#include "check/dispatch_folding_cases.hpp"
#include "ops/ops.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

// The first dispatch of the case's first node as the executor would plan it on this device.
cogstereo::ops::KernelDispatch plannedDispatch(const check::KernelCase& kc) {
  check::CaseGraph plan(check::Fill::Exact);
  kc.build(plan);
  const DeviceInfo& dev = context().device();
  const cogstereo::ops::PlanOptions o{&dev, dev.preferSharedMemory()};
  const auto k = cogstereo::ops::planNode(plan.graph, 0, o);
  REQUIRE(!k.dispatches.empty());
  return k.dispatches[0];
}

void runExact(const check::KernelCase& kc) {
  for (const check::CaseResult& r : check::runKernelCase(context(), kc)) {
    CAPTURE(r.label);
    CHECK_MESSAGE(r.passed, r.detail);
  }
}

}  // namespace

TEST_CASE("a one-dimensional dispatch past 65535 workgroups folds into y and runs") {
  const check::KernelCase kc = check::dispatchFoldingCases().at(0);
  const auto d = plannedDispatch(kc);
  CAPTURE(d.groups[0]);
  CHECK(d.groups[0] <= context().device().maxComputeWorkGroupCount[0]);
  CHECK(uint64_t{d.groups[0]} * d.groups[1] > 65535);
  runExact(kc);
}

TEST_CASE("GEMM tiles past 65535 along x fold into z and run") {
  const check::KernelCase kc = check::dispatchFoldingCases().at(1);
  const auto d = plannedDispatch(kc);
  CAPTURE(d.groups[0]);
  CHECK(d.groups[0] <= context().device().maxComputeWorkGroupCount[0]);
  CHECK(uint64_t{d.groups[0]} * d.groups[2] > 65535);
  runExact(kc);
}
