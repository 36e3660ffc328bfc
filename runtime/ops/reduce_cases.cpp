// reduce: means and maxima over the spatial axes and over the channels, in the reference's
// order, so equal on every driver where nothing fuses; Selective-IGEV's attentions at 1/16 of
// 240x320, channel counts that leave padding lanes, batch 2, a single pixel and a single channel.
#include <string>

#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

KernelCase reduceCase(std::string name, Shape x, ReduceOp op, ReduceAxes axes) {
  name += std::string(op == ReduceOp::Max ? ", max" : ", mean") +
          (axes == ReduceAxes::Spatial ? " over H and W" : " over C");
  return {.name = std::move(name),
          .build = [=](CaseGraph& cg) { cg.output("y", cg.graph.reduce(cg.input("x", x), op, axes)); },
          .rule = {.tolerance = {0, 0}}};
}

}  // namespace

std::vector<KernelCase> kernelCasesReduce() {
  std::vector<KernelCase> cases;
  for (ReduceOp op : {ReduceOp::Mean, ReduceOp::Max})
    for (ReduceAxes axes : {ReduceAxes::Spatial, ReduceAxes::Channels}) {
      cases.push_back(reduceCase("Selective-IGEV at 1/16 of 240x320", {1, 128, 15, 20}, op, axes));
      cases.push_back(reduceCase("batch 2, C % 4 == 1", {2, 5, 7, 3}, op, axes));
      cases.push_back(reduceCase("one pixel, 6 channels", {1, 6, 1, 1}, op, axes));
      cases.push_back(reduceCase("one channel, 4x9", {1, 1, 4, 9}, op, axes));
    }
  return cases;
}

}  // namespace cogstereo::check
