// Group-wise correlation: IGEV's 8 groups of 12, group sizes that straddle texels, disparities
// beyond the width, batch 2.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

KernelCase gwcCase(std::string name, Shape features, int groups, int disparities) {
  return {.name = std::move(name),
          .build =
              [=](CaseGraph& cg) {
                cg.output("v",
                          cg.graph.gwcVolume(cg.input("l", features), cg.input("r", features), groups, disparities));
              },
          .rule = {.tolerance = {1e-6, 1e-5}}};
}

}  // namespace

std::vector<KernelCase> kernelCasesGwcVolume() {
  return {
      gwcCase("IGEV: 96 ch in 8 groups, 48 disparities", {1, 96, 6, 60}, 8, 48),
      gwcCase("groups of 5 straddle texels, 2 groups (padding lanes)", {1, 10, 4, 9}, 2, 3),
      gwcCase("groups of 1, 6 groups", {1, 6, 3, 11}, 6, 5),
      gwcCase("batch 2, groups of 3, disparities > W", {2, 9, 3, 7}, 3, 10),
      gwcCase("one group of 7 channels, 1 disparity", {1, 7, 2, 5}, 1, 1),
      gwcCase("disparities not a multiple of the per-invocation run", {1, 16, 2, 13}, 4, 13),
      gwcCase("groups of 8, 3 groups: whole texels per group and a padding lane", {1, 24, 3, 10}, 3, 6),
  };
}

}  // namespace cogstereo::check
