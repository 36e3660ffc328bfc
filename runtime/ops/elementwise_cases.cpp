// Activations: each kind on 7 channels (padding lanes) over [-8, 8], GELU across its far tails,
// and a tensor larger than one dispatch row of workgroups. Binary ops: add and mul with every
// broadcast form of b, an input or a constant, and over a volume's depth.
#include <string>

#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

// One rounding per element (max, a slope, one add or mul): equal on every driver, random data
// included.
const Rule kEqual{.tolerance = {0, 0}};
// exp, tanh and erf: within the tolerance, never bit for bit.
const Rule kTranscendental{.tolerance = {1e-6, 1e-5}, .exactEqual = false, .equalWithoutFma = false};

KernelCase activationCase(std::string name, ActivationSpec act, Rule rule, Shape shape = {2, 7, 5, 9}) {
  return {.name = std::move(name),
          .build = [=](CaseGraph& cg) { cg.output("y", cg.graph.activation(cg.input("x", shape, -8.0f, 8.0f), act)); },
          .rule = rule};
}

// A dense sweep of [-12, 12], the far negative tail included, where tanh approximations and
// erf = 1 - erfc lose all relative accuracy. Fixed data: one fill is enough.
KernelCase geluSweep() {
  return {.name = "GELU is exact-erf GELU across [-12, 12]",
          .build =
              [](CaseGraph& cg) {
                HostTensor x({1, 4, 1, 4000});
                for (size_t i = 0; i < x.data.size(); ++i)
                  x.data[i] = -12.0f + 24.0f * static_cast<float>(i) / x.data.size();
                cg.output("y", cg.graph.activation(cg.input("x", x), {Activation::GELU}));
              },
          .rule = {.tolerance = {1e-7, 2e-6}, .exactEqual = false, .equalWithoutFma = false},
          .fills = {Fill::Random}};
}

KernelCase binaryCase(BinaryOp op, Shape a, Shape b, bool bConstant) {
  return {.name = std::string(op == BinaryOp::Add ? "add " : "mul ") + a.str() + " and " + b.str() +
                  (bConstant ? " constant" : ""),
          .build =
              [=](CaseGraph& cg) {
                const TensorRef ta = cg.input("a", a);
                const TensorRef tb = bConstant ? cg.constant("b", b) : cg.input("b", b);
                cg.output("y", cg.graph.binary(op, ta, tb));
              },
          .rule = kEqual};
}

}  // namespace

std::vector<KernelCase> kernelCasesActivation() {
  return {
      activationCase("none", {Activation::None}, kEqual),
      activationCase("ReLU", {Activation::ReLU}, kEqual),
      activationCase("ReLU6", {Activation::ReLU6}, kEqual),
      activationCase("LeakyReLU 0.01", {Activation::LeakyReLU, 0.01f}, kEqual),
      activationCase("LeakyReLU 0.2", {Activation::LeakyReLU, 0.2f}, kEqual),
      activationCase("sigmoid", {Activation::Sigmoid}, kTranscendental),
      activationCase("tanh", {Activation::Tanh}, kTranscendental),
      activationCase("GELU", {Activation::GELU}, kTranscendental),
      geluSweep(),
      // 1.2 M texels: far more workgroups than one x row allows on many GPUs.
      activationCase("ReLU over 1x64x240x320", {Activation::ReLU}, kEqual, {1, 64, 240, 320}),
  };
}

std::vector<KernelCase> kernelCasesBinary() {
  std::vector<KernelCase> cases;
  const Shape image{2, 6, 5, 7};
  for (BinaryOp op : {BinaryOp::Add, BinaryOp::Mul})
    for (const Shape& b : {image, Shape{1, 6, 1, 1}, Shape{1, 1, 1, 1}, Shape{2, 1, 5, 7}, Shape{1, 6, 5, 1},
                           Shape{2, 6, 1, 7}, Shape{1, 1, 5, 7}})
      for (bool bConstant : {false, true}) cases.push_back(binaryCase(op, image, b, bConstant));
  // IGEV's feature gate: a {N, C, D, H, W} volume times an image {N, C, 1, H, W}; also a full
  // volume, a per-channel constant and a depth profile {1, C, D, 1, 1}.
  const Shape volume{.n = 2, .c = 6, .h = 5, .w = 7, .d = 3};
  for (BinaryOp op : {BinaryOp::Add, BinaryOp::Mul})
    for (const Shape& b : {volume, image, Shape{1, 6, 1, 1}, Shape{.c = 6, .d = 3}})
      cases.push_back(binaryCase(op, volume, b, false));
  return cases;
}

}  // namespace cogstereo::check
