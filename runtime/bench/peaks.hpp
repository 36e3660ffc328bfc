#pragma once
// What the device can do, measured with synthetic kernels (vkpeak's and clpeak's practice):
// fp32 and fp16 multiply-add throughput (shaders/bench_fma.comp, bench_fma16.comp), device memory bandwidth copying and
// reading as the runtime's kernels do (bench_copy.comp), host-device transfer through the
// staging memory the executor uses, the GPU time of an empty dispatch and the wall time from
// vkQueueSubmit to its fence. The roofline of `cogstereo bench` is drawn from these.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bench/stats.hpp"
#include "cogstereo/context.hpp"

namespace cogstereo::bench {

struct Peaks {
  Summary fp32Gflops;
  std::optional<Summary> fp16Gflops;  // where the device has fp16 arithmetic and the build its shader
  std::string fp16Missing;            // why there is no fp16 figure
  Summary copyGBps, readGBps;         // device memory; copy counts the bytes read and written
  Summary uploadGBps, downloadGBps;   // staging -> device and back (vkCmdCopyBuffer)
  Summary emptyDispatchUs;            // one workgroup that does nothing, between GPU timestamps
  Summary submitToFenceUs;            // an empty command buffer, wall clock
  bool timestamps = true;             // false: GPU times are wall clock (no timestamp queries)
};

// Each figure over `reps` measurements; buffers of `bufferBytes` (64 MiB by default, within
// every device's single-allocation limit). Throws cogstereo::Error.
Peaks measurePeaks(Context& context, int reps, uint64_t bufferBytes = 64ull << 20);

// The peak kernels' outputs, for their tests against a CPU reference. bench_copy over `input`
// (floats, 4 per texel), 64-invocation workgroups of PER_INVOCATION texels each: the copy, or in
// read mode one sum per invocation. bench_fma: one vec4 per invocation of `groups` workgroups.
std::vector<float> benchCopyOutput(Context& context, const std::vector<float>& input, bool copy, uint32_t perInvocation,
                                   uint32_t groups);
// fp16: the same through bench_fma16 (Unsupported where Peaks::fp16Missing would say why).
std::vector<float> benchFmaOutput(Context& context, uint32_t groups, uint32_t iterations, bool fp16 = false);
// Why the fp16 peak cannot be measured on the context's device; "" when it can.
std::string fp16Unavailable(const Context& context);

}  // namespace cogstereo::bench
