#pragma once
// Byte arithmetic shared by the compile stages (sizes in messages: vk/size_text.hpp).
#include <cstdint>

namespace cogstereo::graph {

inline uint64_t alignUp(uint64_t v, uint64_t a) { return (v + a - 1) / a * a; }

}  // namespace cogstereo::graph
