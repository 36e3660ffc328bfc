// Context upsampling (IGEV's softmax-weighted 3x3 window of scale * disp): IGEV's factor 4,
// batch 2 with odd sizes, factors 2 and 1, a single pixel whose window is all outside but the
// centre; and one-hot and flat logits, where every exp is exact.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

struct Upsample {
  int64_t n, h, w, factor;
  float scale;
};

Shape logitShape(const Upsample& u) { return {u.n, 9, u.factor * u.h, u.factor * u.w}; }

// The shader's exp differs from the C library's by a few ulps in each of 9 weights, times
// |scale * disp| <= 4: random data only, within 2e-6.
KernelCase randomLogitsCase(std::string name, Upsample u) {
  return {.name = std::move(name),
          .build =
              [=](CaseGraph& cg) {
                const TensorRef disp = cg.input("disp", {u.n, 1, u.h, u.w});
                cg.output("y", cg.graph.contextUpsample(disp, cg.input("logits", logitShape(u), -6.0f, 6.0f), u.scale));
              },
          .rule = {.tolerance = {2e-6, 2e-6}, .exactEqual = false, .equalWithoutFma = false},
          .fills = {Fill::Random}};
}

// One-hot: tap k gets 0, the others -200, whose exp is 0 in fp32, so the weight is exactly 1 and
// the output scale * disp at that tap (or 0 outside). Flat: every weight 1/9. Every exp is exact,
// so on any driver the output must equal the reference's: a tolerance of 0.
KernelCase exactWeightsCase(bool oneHot) {
  const Upsample u{2, 3, 5, 4, 4.0f};
  return {.name = oneHot ? "one-hot logits: each window tap exactly" : "flat logits: weights 1/9",
          .build =
              [=](CaseGraph& cg) {
                HostTensor logits(logitShape(u), oneHot ? -200.0f : 0.5f);
                if (oneHot)
                  for (int64_t b = 0; b < u.n; ++b)
                    for (int64_t y = 0; y < u.factor * u.h; ++y)
                      for (int64_t x = 0; x < u.factor * u.w; ++x) logits.at(b, (y * 7 + x * 3 + b) % 9, y, x) = 0.0f;
                const TensorRef disp = cg.input("disp", {u.n, 1, u.h, u.w});
                cg.output("y", cg.graph.contextUpsample(disp, cg.input("logits", std::move(logits)), u.scale));
              },
          .rule = {.tolerance = {0.0, 0.0}}};
}

}  // namespace

std::vector<KernelCase> kernelCasesContextUpsample() {
  return {
      randomLogitsCase("IGEV at 64x96: 16x24, factor 4", {1, 16, 24, 4, 4.0f}),
      randomLogitsCase("batch 2, 3x5, factor 4", {2, 3, 5, 4, 4.0f}),
      randomLogitsCase("5x3, factor 2, scale 1.5", {1, 5, 3, 2, 1.5f}),
      randomLogitsCase("a single pixel, factor 3: every tap but the centre outside", {1, 1, 1, 3, 4.0f}),
      randomLogitsCase("4x4, factor 1", {1, 4, 4, 1, 4.0f}),
      exactWeightsCase(true),
      exactWeightsCase(false),
  };
}

}  // namespace cogstereo::check
