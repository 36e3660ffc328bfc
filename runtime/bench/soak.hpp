#pragma once
// cogstereo bench soak: a long run that shows nothing grows or drifts. Back-to-back inferences on
// one compiled network, then compile/destroy cycles, with host RSS and the device memory the
// runtime holds at each phase's start and end, and every output compared bit for bit with the
// first.
#include <cstdint>
#include <cstdio>
#include <string>

#include "bench/network.hpp"
#include "cogstereo/context.hpp"

namespace cogstereo::bench {

struct SoakOptions {
  std::string model = "igev", weights;
  NetworkShape shape{64, 96, 2, 70};
  int runs = 1000, cycles = 100;
};

struct MemorySample {
  uint64_t rssBytes = 0;        // the process's resident set (/proc/self/statm)
  uint64_t deviceReserved = 0;  // device memory blocks the runtime's allocator holds
  uint64_t deviceUsed = 0;      // of which suballocated
};
MemorySample sampleMemory(Context& ctx);

struct SoakResult {
  std::string model, device;
  MemorySample start, afterCompile, afterRuns, afterFirstCycle, afterCycles;
  double msPerRun = 0, msPerCycle = 0;
  int runs = 0, cycles = 0, mismatches = 0;  // outputs whose bits differ from the first run's
};
SoakResult runSoak(Context& ctx, const SoakOptions& options);
void printSoak(std::FILE* out, const SoakResult& r);

}  // namespace cogstereo::bench
