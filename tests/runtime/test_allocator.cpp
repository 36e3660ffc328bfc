// The sub-allocator: few blocks, aligned and disjoint ranges, coalescing, limits.
#include <doctest/doctest.h>

#include <algorithm>
#include <random>

#include "test_util.hpp"
#include "vk/allocator.hpp"
#include "vk/context_impl.hpp"

using namespace testutil;
using cogstereo::vk::Allocation;
using cogstereo::vk::MemoryUsage;

TEST_CASE("many small allocations share one block, aligned and disjoint") {
  auto& alloc = *context().impl().allocator;
  const auto before = alloc.stats();
  std::vector<Allocation> as;
  std::mt19937 rng(3);
  for (int i = 0; i < 300; ++i) as.push_back(alloc.allocate(1 + rng() % 50000, MemoryUsage::Device, "test"));
  const auto during = alloc.stats();
  CHECK(during.blocks - before.blocks <= 1);
  for (const auto& a : as) CHECK(a.offset % alloc.alignment() == 0);
  std::vector<std::pair<VkDeviceSize, VkDeviceSize>> ranges;
  for (const auto& a : as)
    if (a.block == as[0].block) ranges.emplace_back(a.offset, a.offset + a.size);
  std::sort(ranges.begin(), ranges.end());
  for (size_t i = 1; i < ranges.size(); ++i) CHECK(ranges[i - 1].second <= ranges[i].first);
  // Free in a shuffled order: the block coalesces back and is released.
  std::shuffle(as.begin(), as.end(), rng);
  for (const auto& a : as) alloc.free(a);
  CHECK(alloc.stats().blocks == before.blocks);
  CHECK(alloc.stats().usedBytes == before.usedBytes);
}

TEST_CASE("freed ranges are reused") {
  auto& alloc = *context().impl().allocator;
  Allocation a = alloc.allocate(1 << 20, MemoryUsage::Device, "a");
  Allocation keep = alloc.allocate(4096, MemoryUsage::Device, "keep");
  const VkDeviceSize offset = a.offset;
  alloc.free(a);
  Allocation b = alloc.allocate(1 << 20, MemoryUsage::Device, "b");
  CHECK(b.block == a.block);
  CHECK(b.offset == offset);
  alloc.free(b);
  alloc.free(keep);
}

TEST_CASE("staging memory is host-visible") {
  auto& alloc = *context().impl().allocator;
  Allocation s = alloc.allocate(1000, MemoryUsage::Staging, "staging");
  REQUIRE(s.mapped != nullptr);
  static_cast<char*>(s.mapped)[999] = 42;  // writable through the mapping
  alloc.free(s);
}

TEST_CASE("a request above maxMemoryAllocationSize is an out-of-memory error naming the request") {
  auto& alloc = *context().impl().allocator;
  const uint64_t tooBig = context().device().maxMemoryAllocationSize + (1ull << 20);
  try {
    alloc.allocate(tooBig, MemoryUsage::Device, "the test tensor");
    FAIL("allocation beyond the device limit succeeded");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::OutOfMemory);
    CHECK(std::string(e.what()).find("the test tensor needs") != std::string::npos);
    CHECK(std::string(e.what()).find("maxMemoryAllocationSize") != std::string::npos);
  }
}
