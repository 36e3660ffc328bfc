// avg_pool2d (count_include_pad): each window summed in PyTorch's order and divided by kernel^2,
// as the reference does, so equal on every driver, random data included; IGEV's pool, odd sizes
// with padding lanes, windows that all cross the border, other kernels and a copy.
#include <string>

#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

KernelCase poolCase(std::string name, Shape x, int kernel, int stride, int pad) {
  return {.name = std::move(name) + ": " + x.str() + ", kernel " + std::to_string(kernel) + ", stride " +
                  std::to_string(stride) + ", pad " + std::to_string(pad),
          .build = [=](CaseGraph& cg) { cg.output("y", cg.graph.avgPool2d(cg.input("x", x), kernel, stride, pad)); },
          .rule = {.tolerance = {0, 0}}};
}

}  // namespace

std::vector<KernelCase> kernelCasesAvgPool2d() {
  return {
      poolCase("IGEV pool2x of net04 at 1/8 of 240x320", {1, 128, 30, 40}, 3, 2, 1),
      poolCase("odd sizes, padding lanes, batch 2", {2, 5, 13, 17}, 3, 2, 1),
      poolCase("every window crosses the border", {1, 3, 2, 2}, 3, 2, 1),
      poolCase("no padding", {2, 6, 9, 8}, 2, 2, 0),
      poolCase("another kernel", {1, 7, 11, 6}, 5, 3, 2),
      poolCase("a copy", {1, 1, 1, 1}, 1, 1, 0),
  };
}

}  // namespace cogstereo::check
