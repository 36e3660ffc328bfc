#pragma once
// The device memory limit a Context applies to every heap (vk/allocator.hpp): a small device's
// memory on any driver, to try what happens when it runs out.
#include <cstdint>
#include <string>

namespace cogstereo::vk {

// "512M", "2G", "1.5GiB", "1048576": bytes, with an optional K, M or G (powers of 1024) and an
// optional "iB" or "B". Throws cogstereo::Error naming `what` for anything else or for zero.
uint64_t parseByteSize(const std::string& text, const std::string& what);

// The options' limit, else COGSTEREO_DEVICE_MEMORY_LIMIT, else 0 (none).
uint64_t effectiveMemoryLimit(uint64_t requested);

}  // namespace cogstereo::vk
