#include "graph/command_buffer_plan.hpp"

#include <limits>

namespace cogstereo::graph {

// discrete: a low-end card of recent years (GTX 1050 class: 1.8 TFLOPS, 112 GB/s) at half its
// peak; integrated and the rest: a low phone GPU (Mali-G52 class, ~100 GFLOPS, ~15 GB/s) at half;
// CPU: lavapipe on this project's 2-core host (114 GFLOPS, 16.7 GB/s copy in
// docs/bench/peaks-lavapipe.json) at about a third, the share its model runs reach.
WorkRate assumedRate(DeviceType type) {
  switch (type) {
    case DeviceType::DiscreteGpu:
      return {900.0, 56.0};
    case DeviceType::Cpu:
      return {40.0, 5.0};
    default:
      return {50.0, 7.5};
  }
}

double defaultCommandBufferBudgetMs(DeviceType type) {
  return type == DeviceType::Cpu ? std::numeric_limits<double>::infinity() : 100.0;
}

std::vector<CommandBufferSpan> planCommandBuffers(const std::vector<Step>& steps,
                                                  const std::vector<size_t>& segmentEnds,
                                                  const std::vector<double>& nodeFlops,
                                                  const std::vector<double>& nodeBytes, WorkRate rate,
                                                  double budgetMs) {
  std::vector<size_t> stepsOfNode(nodeFlops.size(), 0);
  for (const Step& s : steps) ++stepsOfNode[static_cast<size_t>(s.node)];
  const auto stepMs = [&](const Step& s) {
    const size_t n = static_cast<size_t>(s.node);
    const double ms = nodeFlops[n] / (rate.gflops * 1e6) + nodeBytes[n] / (rate.gbPerSecond * 1e6);
    return ms / static_cast<double>(stepsOfNode[n]);
  };
  std::vector<CommandBufferSpan> spans;
  size_t step = 0;
  for (size_t seg = 0; seg < segmentEnds.size(); ++seg) {
    CommandBufferSpan span{step, step, seg, false, 0.0};
    for (; step < steps.size() && static_cast<size_t>(steps[step].node) < segmentEnds[seg]; ++step) {
      const double ms = stepMs(steps[step]);
      if (span.endStep > span.firstStep && span.estimatedMs + ms > budgetMs) {
        spans.push_back(span);
        span = {step, step, seg, false, 0.0};
      }
      span.endStep = step + 1;
      span.estimatedMs += ms;
    }
    span.endsSegment = true;
    spans.push_back(span);
  }
  return spans;
}

}  // namespace cogstereo::graph
