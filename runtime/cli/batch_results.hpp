#pragma once
// What `cogstereo stereo` batch mode did, as JSON (--results, or a shard's summary beside its
// outputs): each pair of its shard, run or skipped because its outputs were there, and its time.
#include <cstddef>
#include <string>
#include <vector>

#include "cli/shard.hpp"

namespace cogstereo::cli {

struct PairDone {
  size_t index;  // in the whole list
  std::string name;
  bool ran;  // false: its outputs were there already
  double inferenceMs;
};

void writeBatchResults(const std::string& path, const std::string& model, const std::string& device, Shard shard,
                       size_t total, const std::vector<PairDone>& done);

}  // namespace cogstereo::cli
