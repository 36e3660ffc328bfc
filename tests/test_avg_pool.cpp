// avg_pool2d against the C++ reference (same order of adds, so bit for bit) and against
// PyTorch on one small case.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

void checkPool(Shape shape, int kernel, int stride, int pad) {
  CAPTURE(shape.str());
  CAPTURE(kernel);
  CAPTURE(stride);
  CAPTURE(pad);
  Graph g;
  const HostTensor x = randomTensor(shape, 7);
  auto y = g.avgPool2d(g.input("x", shape), kernel, stride, pad);
  g.output("y", y);
  g.output("probe", paddingProbe(g, y, "probe"));
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"x", x}});
  CHECK(sameBits(out.at("y"), cogstereo::ops::referenceAvgPool2d(x, kernel, stride, pad)));
  CHECK(allFinite(out.at("probe")));
}

}  // namespace

TEST_CASE("avg_pool2d sums each window in PyTorch's order and divides by kernel^2, bit for bit") {
  checkPool({1, 128, 30, 40}, 3, 2, 1);  // IGEV pool2x of net04 at 1/8 of 240x320
  checkPool({2, 5, 13, 17}, 3, 2, 1);    // odd sizes, channels not a multiple of 4, batch 2
  checkPool({1, 3, 2, 2}, 3, 2, 1);      // every window crosses the border
  checkPool({2, 6, 9, 8}, 2, 2, 0);      // no padding
  checkPool({1, 7, 11, 6}, 5, 3, 2);     // another kernel
  checkPool({1, 1, 1, 1}, 1, 1, 0);      // a copy
}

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
