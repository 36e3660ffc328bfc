// Activations and binary ops: their kernel cases (ops/elementwise_cases.cpp: every activation,
// GELU's tails, a tensor past one dispatch row, every broadcast form, volumes), and the builders'
// rejection of volumes where an op takes images.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

TEST_CASE("activation matches the reference on its kernel cases") { checkKernelCases(OpKind::Activation); }

TEST_CASE("binary matches the reference on its kernel cases") { checkKernelCases(OpKind::Binary); }

TEST_CASE("ops written for images reject a volume, naming it") {
  Graph g;
  Shape v{1, 8, 6, 7};
  v.d = 4;
  auto x = g.input("x", v);
  CHECK_THROWS_WITH(g.resize(x, 12, 14, ResizeMode::Nearest, "up"),
                    "up: input 0 is the volume 1x8x4x6x7; resize takes images (depth 1)");
  CHECK(g.shape(g.activation(x, {Activation::ReLU})) == v);
  Shape w3{8, 8, 3, 3};
  w3.d = 3;
  auto img = g.input("img", {1, 8, 6, 7});
  CHECK_THROWS_WITH(g.conv2d(img, g.constant("w3", HostTensor(w3)), std::nullopt, {}, {}, "c2"),
                    "c2: weight 8x8x3x3x3 has a kernel depth; conv2d takes {Cout, Cin/groups, KH, KW}");
}
