// Conv3d: IGEV's layers at small, odd sizes, channel counts that are not multiples of 4,
// batch 2. Inputs of up to 16 channels run the row kernel, wider ones and 1x1x1 layers the GEMM;
// with shared memory (GPUs) every case runs the GEMM's shared path.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

Shape volume(int64_t n, int64_t c, int64_t d, int64_t h, int64_t w) { return {.n = n, .c = c, .h = h, .w = w, .d = d}; }

const ActivationSpec kLeaky{Activation::LeakyReLU, 0.01f};

// A cube kernel k x k x k.
KernelCase convCase(std::string name, Shape x, int cout, int k, Conv3dParams p, ActivationSpec act, bool bias = true) {
  return {.name = std::move(name),
          .build =
              [=](CaseGraph& cg) {
                const TensorRef in = cg.input("x", x);
                // Weights in [-0.5, 0.5] keep random sums of many products near 1.
                const TensorRef w = cg.constant("w", volume(cout, x.c, k, k, k), -0.5f, 0.5f);
                std::optional<TensorRef> b;
                if (bias) b = cg.constant("b", {1, cout, 1, 1});
                cg.output("y", cg.graph.conv3d(in, w, b, p, act));
              },
          .variants = sharedMemoryVariants({}),
          .fp16Arithmetic = true,
          .fp16ArithmeticOfRange = fp16SumOfRange(x.c * k * k * k)};
}

}  // namespace

std::vector<KernelCase> kernelCasesConv3d() {
  return {
      convCase("k3 s1 p1 8->8 (corr_stem)", volume(1, 8, 6, 7, 9), 8, 3, {1, 1}, kLeaky),
      convCase("k3 s2 p1 8->16, odd extents (conv1.0)", volume(1, 8, 7, 9, 11), 16, 3, {2, 1}, kLeaky),
      convCase("k3 s2 p1 16->32, batch 2, even and odd", volume(2, 16, 6, 5, 8), 32, 3, {2, 1}, kLeaky),
      convCase("k3 s1 p1 48->48", volume(1, 48, 3, 4, 5), 48, 3, {1, 1}, kLeaky),
      convCase("k3 s2 p1 21->6, batch 2, odd extents (gemm kernel)", volume(2, 21, 5, 7, 9), 6, 3, {2, 1}, {}),
      convCase("k3 s1 p1 8->12, rows longer than one tile", volume(1, 8, 2, 3, 19), 12, 3, {1, 1}, kLeaky),
      convCase("k1 s1 p0 64->32 (agg_0.0)", volume(1, 64, 3, 5, 6), 32, 1, {1, 0}, kLeaky),
      convCase("k1 s1 p0 32->16, batch 2", volume(2, 32, 4, 3, 5), 16, 1, {1, 0}, kLeaky),
      convCase("k3 p1 8->1, no bias or activation (classifier)", volume(1, 8, 5, 6, 7), 1, 3, {1, 1}, {}, false),
      convCase("k3 p1 3->5, batch 2", volume(2, 3, 4, 5, 3), 5, 3, {1, 1}, {Activation::ReLU}),
      convCase("k3 s2 p0 shrinks", volume(1, 5, 7, 5, 6), 6, 3, {2, 0}, {}),
      convCase("k2 s3 p1 (strides skip voxels)", volume(1, 4, 8, 7, 6), 4, 2, {3, 1}, {}),
  };
}

}  // namespace cogstereo::check
