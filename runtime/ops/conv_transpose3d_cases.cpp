// ConvTranspose3d: IGEV's k4 s2 p1 upsampling layers at small, odd sizes, channel counts that
// are not multiples of 4, batch 2, and phases with uneven taps or none.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

Shape volume(int64_t n, int64_t c, int64_t d, int64_t h, int64_t w) { return {.n = n, .c = c, .h = h, .w = w, .d = d}; }

const ActivationSpec kLeaky{Activation::LeakyReLU, 0.01f};

// A cube kernel k x k x k; the weight is {Cin, Cout, k, k, k}.
KernelCase transposedCase(std::string name, Shape x, int cout, int k, Conv3dParams p, ActivationSpec act,
                          bool bias = true) {
  return {.name = std::move(name),
          .build =
              [=](CaseGraph& cg) {
                const TensorRef in = cg.input("x", x);
                // Weights in [-0.5, 0.5] keep random sums of many products near 1.
                const TensorRef w = cg.constant("w", volume(x.c, cout, k, k, k), -0.5f, 0.5f);
                std::optional<TensorRef> b;
                if (bias) b = cg.constant("b", {1, cout, 1, 1});
                cg.output("y", cg.graph.convTranspose3d(in, w, b, p, act));
              },
          .variants = sharedMemoryVariants({}),
          .fp16Arithmetic = true,
          .fp16ArithmeticOfRange = fp16SumOfRange(x.c * k * k * k)};
}

}  // namespace

std::vector<KernelCase> kernelCasesConvTranspose3d() {
  return {
      transposedCase("k4 s2 p1 48->32 (conv3_up)", volume(1, 48, 3, 4, 5), 32, 4, {2, 1}, kLeaky),
      transposedCase("k4 s2 p1 32->16, batch 2 (conv2_up)", volume(2, 32, 2, 3, 4), 16, 4, {2, 1}, kLeaky),
      transposedCase("k4 s2 p1 16->8, no bias or activation (conv1_up)", volume(1, 16, 3, 5, 4), 8, 4, {2, 1}, {},
                     false),
      transposedCase("k4 s2 p1 3->5, odd extents", volume(2, 3, 3, 5, 7), 5, 4, {2, 1}, {}),
      transposedCase("k3 s2 p1 (phases with 2 and 1 taps)", volume(1, 6, 3, 4, 3), 7, 3, {2, 1}, {Activation::ReLU}),
      transposedCase("k2 s2 p0 8->1, single voxel", volume(1, 8, 1, 1, 1), 1, 2, {2, 0}, {}),
      transposedCase("k1 s2 p0 (phases without taps give the bias)", volume(1, 4, 3, 2, 3), 4, 1, {2, 0}, {}),
      transposedCase("k3 s1 p1 (a flipped 3x3x3 conv)", volume(1, 4, 3, 4, 5), 6, 3, {1, 1}, {}),
  };
}

}  // namespace cogstereo::check
