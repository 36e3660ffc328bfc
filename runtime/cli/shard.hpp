#pragma once
// --shard I/N: a deterministic split of a sorted work list over N processes (a cluster job
// array's tasks, docs/cluster.md).
#include <cstddef>
#include <string>

namespace cogstereo::cli {

struct Shard {
  int index = 0, count = 1;  // shard `index` of `count`, 0-based

  // Item i of the list belongs to shard i mod count: the split is the same in every rerun over
  // the same list, and shards differ by at most one item.
  bool owns(size_t item) const { return static_cast<int>(item % static_cast<size_t>(count)) == index; }
  std::string str() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// "I/N" with 0 <= I < N; a UsageError naming the value otherwise.
Shard parseShard(const std::string& text);

}  // namespace cogstereo::cli
