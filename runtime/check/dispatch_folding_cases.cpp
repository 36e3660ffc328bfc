#include "check/dispatch_folding_cases.hpp"

namespace cogstereo::check {

std::vector<KernelCase> dispatchFoldingCases() {
  // Depthwise 3x3 runs the direct conv kernel, one invocation per output texel, 64 to a
  // workgroup: 2 channel texels x 1024 x 2100 pixels need 67200 workgroups.
  KernelCase depthwise{.name = "depthwise 3x3, 1x8x1024x2100",
                       .build =
                           [](CaseGraph& cg) {
                             const Conv2dParams p{.padH = 1, .padW = 1, .groups = 8};
                             cg.output("y", cg.graph.conv2d(cg.input("x", {1, 8, 1024, 2100}),
                                                            cg.constant("w", {8, 1, 3, 3}), std::nullopt, p));
                           },
                       .fills = {Fill::Exact}};
  // A 1x1 conv is a GEMM over the pixels; lavapipe's tile holds 8 x 8 = 64 pixels, so 2048 x
  // 2100 pixels need 67200 tiles.
  KernelCase gemm{.name = "1x1 conv, 1x4x2048x2100",
                  .build =
                      [](CaseGraph& cg) {
                        cg.output("y", cg.graph.conv2d(cg.input("x", {1, 4, 2048, 2100}),
                                                       cg.constant("w", {4, 4, 1, 1}), std::nullopt, {}));
                      },
                  .fills = {Fill::Exact}};
  return {std::move(depthwise), std::move(gemm)};
}

}  // namespace cogstereo::check
