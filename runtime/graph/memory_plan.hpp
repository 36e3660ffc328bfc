#pragma once
// Lifetime-based memory planning: tensors whose lifetimes do not overlap may share bytes.
#include <cstdint>
#include <vector>

#include "cogstereo/executor.hpp"

namespace cogstereo::graph {

struct PlanRequest {
  int tensor = -1;
  uint64_t bytes = 0;
  int firstUse = 0, lastUse = 0;  // inclusive; a node's inputs and output overlap at its index
  int scratchNode = -1;           // a node's scratch memory (tensor -1): that node
};

// Greedy by size: the largest tensors are placed first, each at the lowest offset that no
// lifetime-overlapping tensor occupies, in the first arena where it fits under maxArenaBytes.
MemoryPlan planMemory(const std::vector<PlanRequest>& requests, uint64_t alignment, uint64_t maxArenaBytes);

// True when no two slots with overlapping lifetimes share a byte (tests, and a debug check).
bool planIsSound(const MemoryPlan& plan);

}  // namespace cogstereo::graph
