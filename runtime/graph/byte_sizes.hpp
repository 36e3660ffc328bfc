#pragma once
// Byte arithmetic shared by the compile stages.
#include <cstdint>
#include <string>

namespace cogstereo::graph {

inline uint64_t alignUp(uint64_t v, uint64_t a) { return (v + a - 1) / a * a; }
// Whole MiB, rounded down: names allocations in out-of-memory errors.
inline std::string mib(uint64_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

}  // namespace cogstereo::graph
