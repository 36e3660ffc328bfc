#pragma once
// Compiling a graph's pipelines on every host thread, for drivers that compile at first dispatch.
//
// lavapipe turns a pipeline into machine code (LLVM) at its first dispatch, not when it is
// created, on the device's one queue thread: the warm-up dispatches of a cold start compile one
// pipeline after another on one core (docs/lavapipe.md §7). Mesa keeps that code in its on-disk
// shader cache, keyed by the shader and by what is bound: each texel binding's format, its
// view's size and its whole buffer's size. So compileAhead() opens helper devices on the same
// physical device, each with a queue thread of its own, and shares the pipelines out between
// them and the graph's own device, one at a time to whichever is free. The graph's device runs
// its warm-up dispatch of the pipeline; a helper dispatches it with zero workgroups over mirror
// bindings of the same formats and sizes, in memory that nothing reads or writes, and the
// graph's device then finds its code in the cache. The helpers open only once a dispatch on the
// graph's device has taken long enough to have compiled: a warm cache opens none.
//
// Helpers only save time: one that fails stops, and the graph's device does what it left.
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cogstereo/context.hpp"
#include "vk/context_impl.hpp"
#include "vk/handles.hpp"
#include "vk/pipeline.hpp"

namespace cogstereo::graph {

struct AheadBinding {
  vk::SetBinding binding;       // on the graph's device
  VkDeviceSize blockBytes = 0;  // the size of binding.range.buffer as a whole
};

// A pipeline's first dispatch in the graph: what the warm-up binds for it.
struct AheadDispatch {
  size_t step = 0;  // its index in the graph's steps
  const vk::PipelineDesc* pipeline = nullptr;
  std::vector<AheadBinding> bindings;
};

struct AheadReport {
  unsigned devices = 0;           // helper devices that opened
  std::vector<size_t> byHelpers;  // the dispatches they compiled, ascending
  // Per dispatch, how long it took from submit to fence on whichever device ran it (0: none did).
  // On lavapipe with a cold cache that is the pipeline's LLVM compile.
  std::vector<double> dispatchMs;
  std::string failure;  // why the first helper that stopped early stopped; empty if none did
};

// How many helper devices pay: one per host thread but the one the graph's device uses, on
// drivers that compile at first dispatch (lavapipe) while Mesa's shader cache is on
// (MESA_SHADER_CACHE_DISABLE unset or false); else none.
unsigned defaultAheadDevices(const DeviceInfo& device);

// Dispatches each of `dispatches` once, on the graph's device (onGraphDevice(i) for dispatch i,
// called on this thread) or on one of `helpers` helper devices, opened at the first dispatch that
// compiled, and returns when all are done.
// An error of onGraphDevice stops the helpers and is rethrown once they have stopped. Without
// onGraphDevice the helpers alone take part, and what they leave when they fail stays undone.
// Each helper waits at most the Context's GPU timeout for a dispatch.
AheadReport compileAhead(const Context::Impl& ctx, const std::vector<AheadDispatch>& dispatches, unsigned helpers,
                         const std::function<void(size_t)>& onGraphDevice);

}  // namespace cogstereo::graph
