// The ConvGRU gates: their kernel cases (ops/gru_gates_cases.cpp), the update's fp32 order on
// hand-computed values, and the builder's checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

TEST_CASE("gruReset matches the reference on its kernel cases") { checkKernelCases(OpKind::GruReset); }

TEST_CASE("gruUpdate matches the reference on its kernel cases") { checkKernelCases(OpKind::GruUpdate); }

TEST_CASE("gruUpdate is ((1 - z) * h) + (z * q), not a rearrangement") {
  // z = 0.1, h = 3, q = 0.3: (0.9 * 3) + 0.03 and h + z * (q - h) differ in fp32.
  const Shape hs{1, 4, 1, 1};
  HostTensor zr({1, 8, 1, 1}, 0.1f), h(hs, 3.0f), q(hs, 0.3f);
  Graph g;
  g.output("y", g.gruUpdate(g.input("h", hs), g.input("zr", zr.shape), g.input("q", hs)));
  Executor exec(context(), g, poisoned());
  const float expected = (1.0f - 0.1f) * 3.0f + 0.1f * 0.3f;
  CHECK(expected != 3.0f + 0.1f * (0.3f - 3.0f));
  CHECK(sameBits(exec.run({{"h", h}, {"zr", zr}, {"q", q}}).at("y"), HostTensor(hs, expected)));
}

TEST_CASE("the GRU gates reject zr, h and q that do not fit together") {
  Graph g;
  auto h = g.input("h", {1, 8, 4, 5});
  auto zrWrong = g.input("zr_wrong", {1, 12, 4, 5});
  auto zrSize = g.input("zr_size", {1, 16, 4, 6});
  auto zr = g.input("zr", {1, 16, 4, 5});
  auto qWrong = g.input("q_wrong", {2, 8, 4, 5});
  CHECK_THROWS_WITH(g.gruReset(zrWrong, h, "reset_a"),
                    "reset_a: zr 1x12x4x5 must be cat[z, r] of h 1x8x4x5: expected 1x16x4x5");
  CHECK_THROWS_WITH(g.gruUpdate(h, zrSize, h, "update_a"),
                    "update_a: zr 1x16x4x6 must be cat[z, r] of h 1x8x4x5: expected 1x16x4x5");
  CHECK_THROWS_WITH(g.gruUpdate(h, zr, qWrong, "update_b"), "update_b: q 2x8x4x5 must have h's shape 1x8x4x5");
  CHECK(g.shape(g.gruUpdate(h, zr, h)) == Shape{1, 8, 4, 5});
}
