#pragma once
// What the device can do, measured with synthetic kernels (vkpeak's and clpeak's practice):
// fp32 multiply-add throughput (shaders/bench_fma.comp), device memory bandwidth copying and
// reading as the runtime's kernels do (bench_copy.comp), host-device transfer through the
// staging memory the executor uses, the GPU time of an empty dispatch and the wall time from
// vkQueueSubmit to its fence. The roofline of `cogstereo bench` is drawn from these.
#include "bench/stats.hpp"
#include "cogstereo/context.hpp"

namespace cogstereo::bench {

struct Peaks {
  Summary fp32Gflops;
  Summary copyGBps, readGBps;        // device memory; copy counts the bytes read and written
  Summary uploadGBps, downloadGBps;  // staging -> device and back (vkCmdCopyBuffer)
  Summary emptyDispatchUs;           // one workgroup that does nothing, between GPU timestamps
  Summary submitToFenceUs;           // an empty command buffer, wall clock
  bool timestamps = true;            // false: GPU times are wall clock (no timestamp queries)
};

// Each figure over `reps` measurements; buffers of `bufferBytes` (64 MiB by default, within
// every device's single-allocation limit). Throws cogstereo::Error.
Peaks measurePeaks(Context& context, int reps, uint64_t bufferBytes = 64ull << 20);

}  // namespace cogstereo::bench
