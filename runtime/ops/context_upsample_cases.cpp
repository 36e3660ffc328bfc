// Context upsampling (IGEV's softmax-weighted 3x3 window of scale * disp): IGEV's factor 4,
// batch 2 with odd sizes, factors 2 and 1, a single pixel whose window is all outside but the
// centre; and one-hot and flat logits, where every exp is exact. Convex upsampling (RAFT-Stereo's
// layout of the same logits): factors 4 and 8, batch 2 at factor 3, one-hot logits.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

struct Upsample {
  int64_t n, h, w, factor;
  float scale;
  bool convex = false;
};

Shape logitShape(const Upsample& u) {
  if (u.convex) return {u.n, 9 * u.factor * u.factor, u.h, u.w};
  return {u.n, 9, u.factor * u.h, u.factor * u.w};
}

TensorRef upsample(CaseGraph& cg, const Upsample& u, TensorRef disp, TensorRef logits) {
  if (u.convex) return cg.graph.convexUpsample(disp, logits, static_cast<int>(u.factor), u.scale);
  return cg.graph.contextUpsample(disp, logits, u.scale);
}

// The shader's exp differs from the C library's by a few ulps in each of 9 weights, times
// |scale * disp| <= 4: random data only, within 2e-6.
KernelCase randomLogitsCase(std::string name, Upsample u) {
  return {.name = std::move(name),
          .build =
              [=](CaseGraph& cg) {
                const TensorRef disp = cg.input("disp", {u.n, 1, u.h, u.w});
                cg.output("y", upsample(cg, u, disp, cg.input("logits", logitShape(u), -6.0f, 6.0f)));
              },
          .rule = {.tolerance = {2e-6, 2e-6}, .exactEqual = false, .equalWithoutFma = false},
          .fills = {Fill::Random}};
}

// One-hot: tap k gets 0, the others -200, whose exp is 0 in fp32, so the weight is exactly 1 and
// the output scale * disp at that tap (or 0 outside). Flat: every weight 1/9. Every exp is exact,
// so on any driver the output must equal the reference's: a tolerance of 0.
KernelCase exactWeightsCase(bool oneHot, bool convex = false) {
  const Upsample u{2, 3, 5, 4, 4.0f, convex};
  std::string name = oneHot ? "one-hot logits: each window tap exactly" : "flat logits: weights 1/9";
  if (convex) name = "convex, " + name;
  return {.name = name,
          .build =
              [=](CaseGraph& cg) {
                HostTensor logits(logitShape(u), oneHot ? -200.0f : 0.5f);
                // Output pixel (y, x)'s tap k: full-resolution channel k, or the convex layout's.
                auto tap = [&](int64_t b, int64_t k, int64_t y, int64_t x) -> float& {
                  if (!convex) return logits.at(b, k, y, x);
                  const int64_t f = u.factor;
                  return logits.at(b, k * f * f + (y % f) * f + x % f, y / f, x / f);
                };
                if (oneHot)
                  for (int64_t b = 0; b < u.n; ++b)
                    for (int64_t y = 0; y < u.factor * u.h; ++y)
                      for (int64_t x = 0; x < u.factor * u.w; ++x) tap(b, (y * 7 + x * 3 + b) % 9, y, x) = 0.0f;
                const TensorRef disp = cg.input("disp", {u.n, 1, u.h, u.w});
                cg.output("y", upsample(cg, u, disp, cg.input("logits", std::move(logits))));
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
      randomLogitsCase("convex, RAFT-Stereo at 64x96: 16x24, factor 4", {1, 16, 24, 4, 4.0f, true}),
      randomLogitsCase("convex, RAFT-Stereo realtime at 64x96: 8x12, factor 8", {1, 8, 12, 8, 8.0f, true}),
      randomLogitsCase("convex, batch 2, 3x5, factor 3, scale 3", {2, 3, 5, 3, 3.0f, true}),
      exactWeightsCase(true, true),
  };
}

}  // namespace cogstereo::check
