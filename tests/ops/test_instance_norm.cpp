// InstanceNorm2d: its kernel cases (ops/instance_norm_cases.cpp: IGEV's planes, padding lanes,
// large means, the fused activations, eps), a constant plane, determinism across runs, and the
// builder's checks.
#include <doctest/doctest.h>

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

TEST_CASE("instance norm rejects a single-pixel plane and a non-positive eps with a clear message") {
  Graph g;
  CHECK_THROWS_WITH(g.instanceNorm(g.input("x", {2, 8, 1, 1}), 1e-5f, {}, "in_a"),
                    "in_a: instance norm needs more than 1 spatial element, got 2x8x1x1");
  CHECK_THROWS_WITH(g.instanceNorm(g.input("y", {1, 8, 2, 2}), 0.0f, {}, "in_b"), "in_b: eps must be positive");
}
