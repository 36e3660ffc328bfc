#include "graph/memory_plan.hpp"

#include <algorithm>
#include <numeric>

#include "cogstereo/error.hpp"

namespace cogstereo {

uint64_t MemoryPlan::totalBytes() const { return std::accumulate(arenaBytes.begin(), arenaBytes.end(), uint64_t(0)); }

uint64_t MemoryPlan::unaliasedBytes() const {
  uint64_t s = 0;
  for (const Slot& slot : slots) s += slot.bytes;
  return s;
}

namespace graph {

namespace {
bool livesOverlap(const MemoryPlan::Slot& a, int first, int last) { return a.firstUse <= last && first <= a.lastUse; }
uint64_t alignUp(uint64_t v, uint64_t a) { return (v + a - 1) / a * a; }
}  // namespace

MemoryPlan planMemory(const std::vector<PlanRequest>& requests, uint64_t alignment, uint64_t maxArenaBytes) {
  std::vector<size_t> order(requests.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return requests[a].bytes > requests[b].bytes; });

  MemoryPlan plan;
  std::vector<std::vector<size_t>> placed;  // per arena: indices into plan.slots
  for (size_t r : order) {
    const PlanRequest& req = requests[r];
    const uint64_t bytes = alignUp(std::max<uint64_t>(req.bytes, 1), alignment);
    if (bytes > maxArenaBytes)
      throw Error(ErrorKind::OutOfMemory, (req.tensor >= 0 ? "tensor #" + std::to_string(req.tensor)
                                                           : "scratch of node #" + std::to_string(req.scratchNode)) +
                                              " needs " + std::to_string(bytes) +
                                              " bytes, more than one memory block may hold (" +
                                              std::to_string(maxArenaBytes) + ")");
    MemoryPlan::Slot slot{req.tensor, 0, 0, bytes, req.firstUse, req.lastUse, req.scratchNode};
    bool done = false;
    for (size_t a = 0; a < placed.size() && !done; ++a) {
      std::vector<std::pair<uint64_t, uint64_t>> busy;  // [offset, end) of live neighbours
      for (size_t s : placed[a])
        if (livesOverlap(plan.slots[s], req.firstUse, req.lastUse))
          busy.emplace_back(plan.slots[s].offset, plan.slots[s].offset + plan.slots[s].bytes);
      std::sort(busy.begin(), busy.end());
      uint64_t offset = 0;
      for (const auto& [begin, end] : busy) {
        if (offset + bytes <= begin) break;
        offset = std::max(offset, end);
      }
      if (offset + bytes <= maxArenaBytes) {
        slot.arena = static_cast<int>(a);
        slot.offset = offset;
        done = true;
      }
    }
    if (!done) {
      placed.emplace_back();
      slot.arena = static_cast<int>(placed.size() - 1);
      slot.offset = 0;
    }
    placed[slot.arena].push_back(plan.slots.size());
    plan.slots.push_back(slot);
  }
  plan.arenaBytes.assign(placed.size(), 0);
  for (const auto& s : plan.slots) plan.arenaBytes[s.arena] = std::max(plan.arenaBytes[s.arena], s.offset + s.bytes);
  // Slots back in request order, so callers can index them as they asked.
  std::vector<MemoryPlan::Slot> ordered(plan.slots.size());
  for (size_t i = 0; i < order.size(); ++i) ordered[order[i]] = plan.slots[i];
  plan.slots = std::move(ordered);
  return plan;
}

bool planIsSound(const MemoryPlan& plan) {
  for (size_t i = 0; i < plan.slots.size(); ++i)
    for (size_t j = i + 1; j < plan.slots.size(); ++j) {
      const auto& a = plan.slots[i];
      const auto& b = plan.slots[j];
      if (a.arena != b.arena || !livesOverlap(a, b.firstUse, b.lastUse)) continue;
      if (a.offset < b.offset + b.bytes && b.offset < a.offset + a.bytes) return false;
    }
  for (const auto& s : plan.slots)
    if (s.arena < 0 || static_cast<size_t>(s.arena) >= plan.arenaBytes.size() ||
        s.offset + s.bytes > plan.arenaBytes[s.arena])
      return false;
  return true;
}

}  // namespace graph
}  // namespace cogstereo
