// All-pairs correlation (IGEV's unscaled bmm per row): IGEV's 96 channels at 160 wide, and
// widths and channel counts off the 8 x 16 tile (partial tiles, padding lanes, batch 2, 1 x 1).
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

KernelCase correlationCase(std::string name, Shape features) {
  return {.name = std::move(name),
          .build =
              [=](CaseGraph& cg) {
                cg.output("c", cg.graph.allPairsCorrelation(cg.input("l", features), cg.input("r", features)));
              },
          .rule = {.tolerance = {1e-5, 1e-5}}};
}

}  // namespace

std::vector<KernelCase> kernelCasesAllPairsCorrelation() {
  return {
      correlationCase("IGEV: 96 ch, 160 wide, 3 rows", {1, 96, 3, 160}),
      correlationCase("batch 2, 5 ch, 13 wide (partial tiles, padding lanes)", {2, 5, 3, 13}),
      correlationCase("1 ch, 1 wide", {1, 1, 2, 1}),
      correlationCase("7 ch, 17 wide, 4 rows", {1, 7, 4, 17}),
      correlationCase("33 ch, 42 wide", {1, 33, 2, 42}),
  };
}

}  // namespace cogstereo::check
