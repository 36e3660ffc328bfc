// Blend: its kernel cases (ops/blend_cases.cpp: w per channel or shared, padding lanes), its
// order of operations on hand-picked values, and the builder's checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

TEST_CASE("blend matches the reference on its kernel cases") { checkKernelCases(OpKind::Blend); }

TEST_CASE("blend is (a * w) + (b * (1 - w)), not a rearrangement") {
  // a = 0.3, b = 3, w = 0.1: 0.03 + (3 * 0.9) and b + w * (a - b) differ in fp32.
  const Shape s{1, 4, 1, 1};
  Graph g;
  g.output("y", g.blend(g.input("a", s), g.input("b", s), g.input("w", {1, 1, 1, 1})));
  Executor exec(context(), g, poisoned());
  const float expected = 0.3f * 0.1f + 3.0f * (1.0f - 0.1f);
  CHECK(expected != 3.0f + 0.1f * (0.3f - 3.0f));
  const auto out =
      exec.run({{"a", HostTensor(s, 0.3f)}, {"b", HostTensor(s, 3.0f)}, {"w", HostTensor({1, 1, 1, 1}, 0.1f)}});
  CHECK(sameBits(out.at("y"), HostTensor(s, expected)));
}

TEST_CASE("blend rejects a b or a weight that does not fit a") {
  Graph g;
  auto a = g.input("a", {1, 8, 4, 5});
  auto bWrong = g.input("b_wrong", {1, 8, 4, 6});
  auto wWrong = g.input("w_wrong", {1, 2, 4, 5});
  CHECK_THROWS_WITH(g.blend(a, bWrong, a, "blend_a"), "blend_a: b 1x8x4x6 must have a's shape 1x8x4x5");
  CHECK_THROWS_WITH(g.blend(a, a, wWrong, "blend_b"),
                    "blend_b: weight 1x2x4x5 fits neither a 1x8x4x5 nor one channel of it, 1x1x4x5");
  CHECK(g.shape(g.blend(a, a, g.input("w", {1, 1, 4, 5}))) == Shape{1, 8, 4, 5});
}
