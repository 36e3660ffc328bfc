// Concat: its kernel cases (ops/concat_cases.cpp) and the builder's checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

TEST_CASE("concat matches the reference on its kernel cases") { checkKernelCases(OpKind::Concat); }

TEST_CASE("concat rejects no inputs and mismatched N, H, W with a clear message") {
  Graph g;
  auto a = g.input("a", {1, 3, 4, 5});
  auto b = g.input("b", {1, 2, 4, 6});
  auto c = g.input("c", {2, 2, 4, 5});
  CHECK_THROWS_WITH(g.concat({}, "cat_a"), "cat_a: concat needs at least one input");
  CHECK_THROWS_WITH(g.concat({a, b}, "cat_b"),
                    "cat_b: input 1 is 1x2x4x6; every input must have input 0's N, H, W and depth (1x3x4x5)");
  CHECK_THROWS_WITH(g.concat({a, a, c}, "cat_c"),
                    "cat_c: input 2 is 2x2x4x5; every input must have input 0's N, H, W and depth (1x3x4x5)");
  CHECK(g.shape(g.concat({a, a, a})).c == 9);
}
