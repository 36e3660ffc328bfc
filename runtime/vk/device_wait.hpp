#pragma once
// The settings of the Context's bounded waits (Context::Impl::waitForFence and friends).
#include <cstdint>

#include "vk/context_impl.hpp"

namespace cogstereo::vk {

constexpr double kDefaultGpuTimeoutSeconds = 600;

// The options' timeout in seconds, else COGSTEREO_GPU_TIMEOUT, else kDefaultGpuTimeoutSeconds, in
// nanoseconds; throws cogstereo::Error for a value that is not a positive number of seconds.
uint64_t gpuTimeoutNs(double requestedSeconds);

// COGSTEREO_SIMULATE_GPU_FAULT: "device-lost" or "timeout", optionally "@N" for the N-th wait
// (default the first); none when unset. Throws cogstereo::Error for another value.
Context::Impl::SimulatedFault simulatedFaultFromEnvironment();

}  // namespace cogstereo::vk
