// Reshape and DepthToChannels: their kernel cases (ops/reshape_cases.cpp) and the builders'
// checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

TEST_CASE("reshape matches the reference on its kernel cases") { checkKernelCases(OpKind::Reshape); }

TEST_CASE("depthToChannels matches the reference on its kernel cases") { checkKernelCases(OpKind::DepthToChannels); }

TEST_CASE("reshape and depthToChannels reject shapes they cannot take") {
  Graph g;
  auto x = g.input("x", {1, 4, 6, 8});
  CHECK_THROWS_WITH(g.reshape(x, {1, 4, 1, 47}, "view_a"),
                    "view_a: cannot view 1x4x6x8 as 1x4x1x47: N and C must stay and D x H x W keep its size");
  CHECK_THROWS_WITH(g.reshape(x, {1, 2, 1, 96}, "view_b"),
                    "view_b: cannot view 1x4x6x8 as 1x2x1x96: N and C must stay and D x H x W keep its size");
  Shape two{1, 2, 3, 3};
  two.d = 4;
  CHECK_THROWS_WITH(g.depthToChannels(g.input("v", two), "d2c"), "d2c: volume 1x2x4x3x3 must have one channel");
}
