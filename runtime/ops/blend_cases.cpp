// Blend (a * w) + (b * (1 - w)): the reference's two products, difference and sum in the same
// order, so equal on every driver, random data included; w per channel or one map shared by
// every channel, with channel counts that leave padding lanes.
#include <string>

#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

KernelCase blendCase(std::string name, Shape a, int64_t weightChannels) {
  return {.name = std::move(name),
          .build =
              [=](CaseGraph& cg) {
                const TensorRef w = cg.input("w", {a.n, weightChannels, a.h, a.w}, 0.0f, 1.0f);
                cg.output("y", cg.graph.blend(cg.input("a", a), cg.input("b", a), w));
              },
          .rule = {.tolerance = {0, 0}}};
}

}  // namespace

std::vector<KernelCase> kernelCasesBlend() {
  return {
      // Selective-IGEV's hidden state at 1/16 of 240x320 and its 1-channel attention.
      blendCase("128 channels, shared w", {1, 128, 15, 20}, 1),
      blendCase("128 channels, w per channel", {1, 128, 15, 20}, 128),
      blendCase("batch 2, C % 4 == 1, shared w", {2, 5, 3, 7}, 1),
      blendCase("batch 2, C % 4 == 2, w per channel", {2, 6, 4, 3}, 6),
      blendCase("one channel: both weight forms are the same", {1, 1, 9, 11}, 1),
  };
}

}  // namespace cogstereo::check
