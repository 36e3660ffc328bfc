// Reduce: its kernel cases (ops/reduce_cases.cpp: both axes, mean and max, padding lanes, batch
// 2), hand-computed values, and the shapes it gives.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

TEST_CASE("reduce matches the reference on its kernel cases") { checkKernelCases(OpKind::Reduce); }

TEST_CASE("reduce gives the mean and max over the pixels of each channel, and over the channels of each pixel") {
  // x[c, h, w] = c * 10 + h * 3 + w on 3 channels of 2x3: per channel mean c * 10 + 2.5, max
  // c * 10 + 5; per pixel mean 10 + h * 3 + w, max 20 + h * 3 + w.
  const Shape s{1, 3, 2, 3};
  HostTensor x(s);
  for (int64_t c = 0; c < 3; ++c)
    for (int64_t h = 0; h < 2; ++h)
      for (int64_t w = 0; w < 3; ++w) x.at(0, c, h, w) = static_cast<float>(c * 10 + h * 3 + w);
  Graph g;
  auto in = g.input("x", s);
  g.output("mean_hw", g.reduce(in, ReduceOp::Mean, ReduceAxes::Spatial));
  g.output("max_hw", g.reduce(in, ReduceOp::Max, ReduceAxes::Spatial));
  g.output("mean_c", g.reduce(in, ReduceOp::Mean, ReduceAxes::Channels));
  g.output("max_c", g.reduce(in, ReduceOp::Max, ReduceAxes::Channels));
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"x", x}});
  CHECK(out.at("mean_hw").shape == Shape{1, 3, 1, 1});
  CHECK(out.at("mean_c").shape == Shape{1, 1, 2, 3});
  for (int64_t c = 0; c < 3; ++c) {
    CHECK(out.at("mean_hw").at(0, c, 0, 0) == static_cast<float>(c * 10) + 2.5f);
    CHECK(out.at("max_hw").at(0, c, 0, 0) == static_cast<float>(c * 10 + 5));
  }
  for (int64_t h = 0; h < 2; ++h)
    for (int64_t w = 0; w < 3; ++w) {
      CHECK(out.at("mean_c").at(0, 0, h, w) == static_cast<float>(10 + h * 3 + w));
      CHECK(out.at("max_c").at(0, 0, h, w) == static_cast<float>(20 + h * 3 + w));
    }
}
