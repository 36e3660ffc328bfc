// InstanceNorm2d: its kernel cases (ops/instance_norm_cases.cpp: IGEV's planes, padding lanes,
// large means, the fused activations, eps), a constant plane, determinism across runs, and the
// builder's checks.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

HostTensor runInstanceNorm(const HostTensor& x) {
  Graph g;
  g.output("y", g.instanceNorm(g.input("x", x.shape)));
  Executor exec(context(), g, poisoned());
  return exec.run({{"x", x}}).at("y");
}

}  // namespace

TEST_CASE("instance norm matches the reference on its kernel cases") { checkKernelCases(OpKind::InstanceNorm); }

TEST_CASE("instance norm of a constant plane is zero") {
  const Shape s{1, 4, 3, 5};
  CHECK(mismatches(runInstanceNorm(HostTensor(s, 7.25f)), HostTensor(s, 0.0f)) == 0);
}

TEST_CASE("instance norm is deterministic: two runs give the same bits") {
  const HostTensor x = randomTensor({1, 9, 60, 80}, 3);
  CHECK(sameBits(runInstanceNorm(x), runInstanceNorm(x)));
}

TEST_CASE(
    "on a GPU a large plane is normalised in slices: two dispatches, the reference's values, same bits each run") {
  // 130 x 170 = 22100 texels: 6 slices of 3684 (the last 3680) and 22 chunks of 1024.
  const auto plan = [](Shape s, DeviceProfile profile) {
    Graph g;
    g.output("y", g.instanceNorm(g.input("x", s), 1e-5f, {Activation::LeakyReLU, 0.01f}, "norm"));
    CompileOptions o = poisoned();
    o.deviceProfile = profile;
    return std::pair{g, o};
  };
  const auto [sliced, desktop] = plan({1, 6, 130, 170}, DeviceProfile::Desktop);
  Executor exec(context(), sliced, desktop);
  CHECK(exec.shadersOf("norm") == std::vector<std::string>{"instance_norm_slices", "instance_norm_apply"});
  const HostTensor x = randomTensor({1, 6, 130, 170}, 11, 49.0f, 51.0f);  // mean 50: the shift matters
  const HostTensor y = exec.run({{"x", x}}).at("y");
  const Comparison cmp = compare(y, cogstereo::ops::referenceRun(sliced, {{"x", x}}).at("y"), {1e-5, 1e-5});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
  CHECK(sameBits(y, exec.run({{"x", x}}).at("y")));
  // A plane of one slice or less keeps the one-workgroup kernel; so does any plane on the CPU.
  const auto [small, smallDesktop] = plan({1, 6, 64, 64}, DeviceProfile::Desktop);
  CHECK(Executor(context(), small, smallDesktop).shadersOf("norm") == std::vector<std::string>{"instance_norm"});
  const auto [cpuGraph, cpu] = plan({1, 6, 130, 170}, DeviceProfile::None);
  CHECK(Executor(context(), cpuGraph, cpu).shadersOf("norm") == std::vector<std::string>{"instance_norm"});
}

TEST_CASE("instance norm rejects a single-pixel plane and a non-positive eps with a clear message") {
  Graph g;
  CHECK_THROWS_WITH(g.instanceNorm(g.input("x", {2, 8, 1, 1}), 1e-5f, {}, "in_a"),
                    "in_a: instance norm needs more than 1 spatial element, got 2x8x1x1");
  CHECK_THROWS_WITH(g.instanceNorm(g.input("y", {1, 8, 2, 2}), 0.0f, {}, "in_b"), "in_b: eps must be positive");
}
