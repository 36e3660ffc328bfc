// Linear layers over token matrices {B, K, 1, M}: the builder's checks. Their kernel cases are
// conv2d's (ops/conv2d_cases.cpp), since a linear layer is a 1x1 convolution.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

TEST_CASE("linear rejects weights that do not fit the token matrix") {
  Graph g;
  auto x = g.input("x", {1, 64, 1, 10});
  CHECK_THROWS_WITH(g.linear(x, g.constant("w", HostTensor({32, 48, 1, 1})), std::nullopt, {}, "proj"),
                    doctest::Contains("proj: weight 32x48x1x1 does not fit input 1x64x1x10; expected {N, 64, 1, 1}"));
  auto img = g.input("img", {1, 64, 4, 10});
  CHECK_THROWS_WITH(g.linear(img, g.constant("w2", HostTensor({32, 64, 1, 1})), std::nullopt, {}, "proj2"),
                    doctest::Contains("proj2: linear takes a token matrix {B, K, 1, M}, got 1x64x4x10"));
}
