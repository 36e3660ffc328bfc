// The lifetime-based planner on its own: soundness on random lifetimes, reuse, limits.
#include <doctest/doctest.h>

#include <random>

#include "cogstereo/error.hpp"
#include "graph/memory_plan.hpp"

using cogstereo::graph::planIsSound;
using cogstereo::graph::planMemory;
using cogstereo::graph::PlanRequest;

TEST_CASE("random lifetimes never share live bytes, and offsets keep the alignment") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<PlanRequest> reqs;
    const int n = 1 + static_cast<int>(rng() % 40);
    for (int i = 0; i < n; ++i) {
      const int first = static_cast<int>(rng() % 30) - 1;
      const int last = first + static_cast<int>(rng() % 8);
      reqs.push_back({i, 1 + rng() % 100000, first, last});
    }
    const uint64_t maxArena = trial % 2 ? (1ull << 40) : 300000;
    const auto plan = planMemory(reqs, 256, maxArena);
    REQUIRE(plan.slots.size() == reqs.size());
    CHECK(planIsSound(plan));
    for (size_t i = 0; i < reqs.size(); ++i) {
      CHECK(plan.slots[i].tensor == reqs[i].tensor);
      CHECK(plan.slots[i].offset % 256 == 0);
      CHECK(plan.slots[i].bytes >= reqs[i].bytes);
    }
    for (uint64_t a : plan.arenaBytes) CHECK(a <= maxArena);
  }
}

TEST_CASE("tensors with disjoint lifetimes reuse the same bytes") {
  const std::vector<PlanRequest> chain = {{0, 1000, 0, 1}, {1, 1000, 1, 2}, {2, 1000, 2, 3}, {3, 1000, 3, 4}};
  const auto plan = planMemory(chain, 16, 1 << 20);
  CHECK(plan.arenaBytes.size() == 1);
  CHECK(plan.totalBytes() == 2 * 1008);  // ping-pong between two buffers
  CHECK(plan.slots[0].offset == plan.slots[2].offset);
  CHECK(plan.slots[0].offset != plan.slots[1].offset);
}

TEST_CASE("a planner that finds no room opens another arena, and rejects what fits none") {
  const std::vector<PlanRequest> live = {{0, 600, 0, 5}, {1, 600, 0, 5}};
  const auto plan = planMemory(live, 16, 1000);
  CHECK(plan.arenaBytes.size() == 2);
  CHECK(planIsSound(plan));
  CHECK_THROWS_WITH(planMemory({{7, 2000, 0, 1}}, 16, 1000), doctest::Contains("tensor #7 needs 2000 bytes"));
}

TEST_CASE("the soundness check itself catches an overlap") {
  cogstereo::MemoryPlan bad;
  bad.arenaBytes = {100};
  bad.slots = {{0, 0, 0, 64, 0, 3}, {1, 0, 32, 64, 2, 4}};
  CHECK(!planIsSound(bad));
  bad.slots[1].firstUse = 4;  // lifetimes no longer overlap
  CHECK(planIsSound(bad));
  bad.arenaBytes = {90};  // the second slot ends at 96: outside its arena
  CHECK(!planIsSound(bad));
}

TEST_CASE("a node's scratch lives only at that node and reuses the bytes of dead tensors") {
  // Tensors 0 -> 1 -> 2 in a chain, 0 and 2 ping-pong in the same bytes; node 3's scratch is
  // live only beside tensor 2, so it takes the bytes of tensor 1 (dead after node 2).
  const std::vector<PlanRequest> reqs = {{0, 1000, 0, 1}, {1, 1000, 1, 2}, {2, 1000, 2, 3}, {-1, 1000, 3, 3, 3}};
  const auto plan = planMemory(reqs, 16, 1 << 20);
  CHECK(planIsSound(plan));
  CHECK(plan.totalBytes() == 2 * 1008);
  CHECK(plan.slots[3].tensor == -1);
  CHECK(plan.slots[3].scratchNode == 3);
  CHECK(plan.slots[3].offset == plan.slots[1].offset);
  CHECK(plan.slots[3].offset != plan.slots[2].offset);
  CHECK_THROWS_WITH(planMemory({{-1, 2000, 4, 4, 4}}, 16, 1000),
                    doctest::Contains("scratch of node #4 needs 2000 bytes"));
}
