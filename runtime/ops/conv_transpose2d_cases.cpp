// ConvTranspose2d (phase-decomposed implicit GEMM): the layers of DAv2 (k4 s4, k2 s2) and IGEV
// (k4 s2 p1), plus uneven phases, output padding, phases without taps and a shrinking border.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

KernelCase convTCase(std::string name, Shape x, int cout, int kh, int kw, ConvTranspose2dParams p,
                     ActivationSpec act = {}, bool bias = true) {
  return {.name = std::move(name),
          .build =
              [=](CaseGraph& cg) {
                const TensorRef in = cg.input("x", x);
                // Weights in [-0.5, 0.5] keep random sums of many products near 1.
                const TensorRef w = cg.constant("w", {x.c, cout, kh, kw}, -0.5f, 0.5f);
                std::optional<TensorRef> b;
                if (bias) b = cg.constant("b", {1, cout, 1, 1});
                cg.output("y", cg.graph.convTranspose2d(in, w, b, p, act));
              },
          .variants = sharedMemoryVariants({}),
          .fp16Arithmetic = true,
          .fp16ArithmeticOfRange = fp16SumOfRange(x.c * kh * kw)};
}

}  // namespace

std::vector<KernelCase> kernelCasesConvTranspose2d() {
  const ConvTranspose2dParams s2{.strideH = 2, .strideW = 2}, s2p1{.strideH = 2, .strideW = 2, .padH = 1, .padW = 1};
  return {
      convTCase("k4 s4 p0 (DAv2 resize 0)", {1, 12, 5, 7}, 10, 4, 4, {.strideH = 4, .strideW = 4}),
      convTCase("k2 s2 p0 (DAv2 resize 1)", {1, 16, 6, 5}, 20, 2, 2, s2, {Activation::ReLU}),
      convTCase("k4 s2 p1 (IGEV neck)", {1, 8, 7, 9}, 6, 4, 4, s2p1, {Activation::LeakyReLU, 0.01f}, false),
      convTCase("k4 s2 p1, 9 outputs (IGEV spx)", {2, 16, 10, 12}, 9, 4, 4, s2p1),
      convTCase("k3 s2 p1 output pad 1 (phases with 2 and 1 taps)", {2, 5, 4, 6}, 7, 3, 3,
                {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1, .outputPadH = 1, .outputPadW = 1}),
      convTCase("k3 s1 p1 (a flipped 3x3 conv)", {1, 4, 5, 5}, 4, 3, 3, {.padH = 1, .padW = 1}, {Activation::ReLU6}),
      convTCase("k1 s2 (phases without taps give the bias)", {1, 4, 3, 3}, 4, 1, 1,
                {.strideH = 2, .strideW = 2, .outputPadH = 1, .outputPadW = 1}),
      convTCase("k5x3 s3x2 p2x1 asymmetric", {1, 6, 4, 5}, 5, 5, 3, {.strideH = 3, .strideW = 2, .padH = 2, .padW = 1}),
      convTCase("k4 s2 p2, output shrinks at the border", {1, 3, 3, 4}, 8, 4, 4,
                {.strideH = 2, .strideW = 2, .padH = 2, .padW = 2}),
      convTCase("k2 s2, 130 outputs", {1, 8, 3, 4}, 130, 2, 2, s2),
      convTCase("k2 s2, single pixel, 1 input channel", {1, 1, 1, 1}, 3, 2, 2, s2),
  };
}

}  // namespace cogstereo::check
