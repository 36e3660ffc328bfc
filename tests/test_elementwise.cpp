// Activations and binary ops against their C++ references, on NaN-poisoned memory and with
// channel counts that leave padding lanes.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

HostTensor runActivation(const HostTensor& x, ActivationSpec act) {
  Graph g;
  g.output("y", g.activation(g.input("x", x.shape), act));
  Executor exec(context(), g, poisoned());
  return exec.run({{"x", x}}).at("y");
}

HostTensor runBinary(BinaryOp op, const HostTensor& a, const HostTensor& b, bool bConstant) {
  Graph g;
  auto ta = g.input("a", a.shape);
  auto tb = bConstant ? g.constant("b", b) : g.input("b", b.shape);
  g.output("y", g.binary(op, ta, tb));
  Executor exec(context(), g, poisoned());
  std::map<std::string, HostTensor> in{{"a", a}};
  if (!bConstant) in["b"] = b;
  return exec.run(in).at("y");
}

}  // namespace

TEST_CASE("activations match the reference") {
  const Shape shape{2, 7, 5, 9};  // 7 channels: the second texel of each pixel has a padding lane
  const HostTensor x = randomTensor(shape, 11, -8.0f, 8.0f);
  struct Case {
    ActivationSpec act;
    Tolerance tol;
  };
  const Case cases[] = {
      {{Activation::None}, {0, 0}},
      {{Activation::ReLU}, {0, 0}},
      {{Activation::ReLU6}, {0, 0}},
      {{Activation::LeakyReLU, 0.01f}, {0, 0}},
      {{Activation::LeakyReLU, 0.2f}, {0, 0}},
      {{Activation::Sigmoid}, {1e-6, 1e-5}},
      {{Activation::Tanh}, {1e-6, 1e-5}},
      {{Activation::GELU}, {1e-6, 1e-5}},
  };
  for (const Case& c : cases) {
    CAPTURE(activationName(c.act.kind));
    const Comparison cmp = compare(runActivation(x, c.act), cogstereo::ops::referenceActivation(x, c.act), c.tol);
    CHECK_MESSAGE(cmp.violations == 0, cmp.str());
  }
}

TEST_CASE("GELU is exact-erf GELU to fp32 accuracy across its range") {
  // Dense sweep including the far negative tail, where tanh-approximations and erf = 1 - erfc
  // lose all relative accuracy.
  HostTensor x({1, 4, 1, 4000});
  for (size_t i = 0; i < x.data.size(); ++i) x.data[i] = -12.0f + 24.0f * static_cast<float>(i) / x.data.size();
  const HostTensor y = runActivation(x, {Activation::GELU});
  const HostTensor r = cogstereo::ops::referenceActivation(x, {Activation::GELU});
  const Comparison cmp = compare(y, r, {1e-7, 2e-6});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
}

TEST_CASE("binary ops with every broadcast form match the reference") {
  const Shape a{2, 6, 5, 7};
  const Shape bs[] = {a, {1, 6, 1, 1}, {1, 1, 1, 1}, {2, 1, 5, 7}, {1, 6, 5, 1}, {2, 6, 1, 7}, {1, 1, 5, 7}};
  for (BinaryOp op : {BinaryOp::Add, BinaryOp::Mul})
    for (const Shape& b : bs)
      for (bool constant : {false, true}) {
        CAPTURE(b.str());
        CAPTURE(constant);
        const HostTensor ta = randomTensor(a, 3), tb = randomTensor(b, 4);
        const HostTensor y = runBinary(op, ta, tb, constant);
        CHECK(mismatches(y, cogstereo::ops::referenceBinary(op, ta, tb)) == 0);
      }
}

TEST_CASE("binary ops broadcast over a volume's depth, as IGEV's feature gate does") {
  // {N, C, D, H, W} volume times a {N, C, 1, H, W} gate; also a per-channel constant, a full
  // volume and a depth profile {1, C, D, 1, 1}.
  Shape a{2, 6, 5, 7};
  a.d = 3;
  Shape depthProfile{1, 6, 1, 1};
  depthProfile.d = 3;
  const Shape bs[] = {a, {2, 6, 5, 7}, {1, 6, 1, 1}, depthProfile};
  for (BinaryOp op : {BinaryOp::Add, BinaryOp::Mul})
    for (const Shape& b : bs) {
      CAPTURE(b.str());
      const HostTensor ta = randomTensor(a, 5), tb = randomTensor(b, 6);
      const HostTensor y = runBinary(op, ta, tb, false);
      CHECK(y.shape == a);
      CHECK(mismatches(y, cogstereo::ops::referenceBinary(op, ta, tb)) == 0);
    }
}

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

TEST_CASE("elementwise covers tensors larger than one dispatch row of workgroups") {
  // 1x64x240x320 = 1.2 M texels: far more workgroups than one x row on many GPUs allows.
  const HostTensor x = randomTensor({1, 64, 240, 320}, 5);
  const HostTensor y = runActivation(x, {Activation::ReLU});
  CHECK(mismatches(y, cogstereo::ops::referenceActivation(x, {Activation::ReLU})) == 0);
}
