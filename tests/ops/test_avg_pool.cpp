// avg_pool2d: its kernel cases (ops/avg_pool_cases.cpp), PyTorch's values on one small case, and
// the builder's checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

TEST_CASE("avg_pool2d matches the reference on its kernel cases") { checkKernelCases(OpKind::AvgPool2d); }

TEST_CASE("avg_pool2d matches PyTorch on a small case") {
  // x[i] = ((i * 37) % 101 - 50) / 7 over 1x2x5x7 (exact in both languages); the expected
  // values are F.avg_pool2d(x, 3, stride=2, padding=1) from PyTorch 1.13, as hex floats.
  const Shape shape{1, 2, 5, 7};
  HostTensor x(shape);
  for (size_t i = 0; i < x.data.size(); ++i) x.data[i] = static_cast<float>(static_cast<int>(i * 37 % 101) - 50) / 7.0f;
  const std::vector<float> expected = {
#include "data/avg_pool_golden.inc"
  };
  Graph g;
  g.output("y", g.avgPool2d(g.input("x", shape), 3, 2, 1));
  Executor exec(context(), g, poisoned());
  CHECK(sameBits(exec.run({{"x", x}}).at("y"), HostTensor({1, 2, 3, 4}, expected)));
}

TEST_CASE("avg_pool2d rejects bad parameters and inputs smaller than the kernel") {
  Graph g;
  auto x = g.input("x", {1, 4, 5, 6});
  CHECK_THROWS_WITH(g.avgPool2d(x, 3, 0, 1, "pool_a"),
                    "pool_a: kernel 3, stride 0, pad 1; expected kernel >= 1, stride >= 1 and 0 <= pad <= kernel / 2");
  CHECK_THROWS_WITH(g.avgPool2d(x, 3, 2, 2, "pool_b"),
                    "pool_b: kernel 3, stride 2, pad 2; expected kernel >= 1, stride >= 1 and 0 <= pad <= kernel / 2");
  CHECK_THROWS_WITH(g.avgPool2d(x, 3, 2, -1, "pool_c"),
                    "pool_c: kernel 3, stride 2, pad -1; expected kernel >= 1, stride >= 1 and 0 <= pad <= kernel / 2");
  CHECK_THROWS_WITH(g.avgPool2d(x, 8, 1, 1, "pool_d"),
                    "pool_d: input 1x4x5x6 padded by 1 is smaller than the kernel 8");
  CHECK(g.shape(g.avgPool2d(x, 3, 2, 1)) == Shape{1, 4, 3, 3});
  auto odd = g.input("odd", {1, 4, 6, 7});
  CHECK(g.shape(g.avgPool2d(odd, 3, 2, 1)) == Shape{1, 4, 3, 4});
}
