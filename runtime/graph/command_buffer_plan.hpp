#pragma once
// How one frame is cut into command buffers. The graph's marks cut it, since run() reports
// progress at each; so does a budget of estimated GPU time, so that no command buffer runs long
// enough to trip a GPU watchdog (Windows resets a GPU whose packet runs past 2 s; Linux and
// phone kernel drivers end jobs after a few seconds). A node's chunks are separate dispatches,
// so a cut may fall between them. The cost is one full barrier per cut.
#include <cstddef>
#include <vector>

#include "cogstereo/context.hpp"
#include "graph/step_builder.hpp"

namespace cogstereo::graph {

// The rate assumed when estimating a command buffer's time: the slowest devices of a class that
// we plan for, at the share of their peak our kernels reach, so that an estimate errs long.
struct WorkRate {
  double gflops = 0.0;
  double gbPerSecond = 0.0;
};
WorkRate assumedRate(DeviceType type);

// The budget when none is asked for, in estimated ms: 100 ms on GPUs, a twentieth of Windows'
// 2 s, so that an estimate ten times short still passes; unbounded on CPU drivers, which have no
// watchdog.
double defaultCommandBufferBudgetMs(DeviceType type);

struct CommandBufferSpan {
  size_t firstStep = 0, endStep = 0;  // steps [firstStep, endStep)
  size_t segment = 0;                 // which of the graph's mark segments it belongs to
  bool endsSegment = false;
  double estimatedMs = 0.0;
};

// segmentEnds: the node count at the end of each mark segment, the last one the node count.
// A node's estimated time is split evenly over its steps. Every segment gets one command buffer
// at least, even one whose nodes dispatch nothing.
std::vector<CommandBufferSpan> planCommandBuffers(const std::vector<Step>& steps,
                                                  const std::vector<size_t>& segmentEnds,
                                                  const std::vector<double>& nodeFlops,
                                                  const std::vector<double>& nodeBytes, WorkRate rate, double budgetMs);

}  // namespace cogstereo::graph
