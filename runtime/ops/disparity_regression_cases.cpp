// Disparity regression: IGEV's 48 bins, batch 2 with odd sizes, 2 bins on one pixel, and
// logits around +300 and -500, where only subtracting the max keeps exp finite and nonzero.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

// Softmax's exp differs by an ulp or two between the shader and libm: random data only, within
// 1e-4 px absolute on disparities up to 47.
KernelCase regressionCase(std::string name, int64_t n, int64_t bins, int64_t h, int64_t w, float lo, float hi) {
  const Shape logits{.n = n, .c = 1, .h = h, .w = w, .d = bins};
  return {
      .name = std::move(name),
      .build = [=](CaseGraph& cg) { cg.output("y", cg.graph.disparityRegression(cg.input("logits", logits, lo, hi))); },
      .rule = {.tolerance = {1e-4, 1e-5}, .exactEqual = false, .equalWithoutFma = false},
      .fills = {Fill::Random}};
}

}  // namespace

std::vector<KernelCase> kernelCasesDisparityRegression() {
  return {
      regressionCase("IGEV 48 bins at 30x40", 1, 48, 30, 40, -4.0f, 4.0f),
      regressionCase("batch 2, 13 bins, 5x7", 2, 13, 5, 7, -2.0f, 2.0f),
      regressionCase("logits around 300: the max is subtracted", 1, 48, 3, 5, 290.0f, 310.0f),
      regressionCase("logits around -500", 1, 9, 2, 3, -510.0f, -490.0f),
      regressionCase("2 bins, 1x1", 1, 2, 1, 1, -1.0f, 1.0f),
  };
}

}  // namespace cogstereo::check
