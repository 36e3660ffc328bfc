// LayerNorm against the double-precision statistics of the reference: token matrices of DINOv2's
// widths and images, channel counts with padding lanes, large means where a one-pass fp32
// variance would cancel, a variance comparable to eps, and a constant row.
#include <string>

#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

constexpr float kEps = 1e-6f;

TensorRef layerNorm(CaseGraph& cg, TensorRef x, float gammaLo, float gammaHi) {
  const int64_t c = cg.graph.shape(x).c;
  return cg.graph.layerNorm(x, cg.constant("gamma", {1, c, 1, 1}, gammaLo, gammaHi), cg.constant("beta", {1, c, 1, 1}),
                            kEps);
}

// Normalising divides by a square root: within the tolerance, on random data only (the ranges
// are the point of the cases).
KernelCase normCase(std::string name, Shape x, float lo, float hi, float gammaLo = 0.5f, float gammaHi = 1.5f) {
  return {.name = std::move(name),
          .build = [=](CaseGraph& cg) { cg.output("y", layerNorm(cg, cg.input("x", x, lo, hi), gammaLo, gammaHi)); },
          .rule = {.tolerance = {1e-5, 1e-5}, .exactEqual = false, .equalWithoutFma = false},
          .fills = {Fill::Random}};
}

// x - mean is exactly 0, so the output is beta exactly, on every driver.
KernelCase constantRow() {
  return {.name = "constant row gives beta",
          .build =
              [](CaseGraph& cg) {
                cg.output("y", layerNorm(cg, cg.input("x", HostTensor({1, 8, 1, 3}, 7.25f)), -1.0f, 1.0f));
              },
          .rule = {.tolerance = {0, 0}}};
}

}  // namespace

std::vector<KernelCase> kernelCasesLayerNorm() {
  // U(m - sqrt 3, m + sqrt 3) has mean m and standard deviation 1.
  const float r3 = 1.7320508f;
  return {
      normCase("ViT-S tokens", {1, 384, 1, 37}, -1.0f, 1.0f),
      normCase("ViT-L tokens", {1, 1024, 1, 21}, -3.0f, 3.0f),
      normCase("ViT-B tokens, batch 2", {2, 768, 1, 9}, -1.0f, 1.0f),
      normCase("image, 5 channels", {1, 5, 6, 7}, -2.0f, 2.0f),
      normCase("image, 130 channels, batch 2", {2, 130, 3, 5}, -1.0f, 1.0f),
      normCase("3 channels", {1, 3, 1, 11}, -1.0f, 1.0f),
      normCase("mean 100, std 1, C 1024", {1, 1024, 1, 19}, 100.0f - r3, 100.0f + r3),
      normCase("mean 100, std 1, C 384", {1, 384, 1, 19}, 100.0f - r3, 100.0f + r3),
      normCase("mean -3000, std 1, C 1024", {1, 1024, 1, 7}, -3000.0f - r3, -3000.0f + r3),
      // The result depends on eps through the reference's formula.
      normCase("variance comparable to eps", {1, 8, 1, 3}, -1e-3f, 1e-3f, -1.0f, 1.0f),
      constantRow(),
  };
}

}  // namespace cogstereo::check
