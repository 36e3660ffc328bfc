#pragma once
// A profiled run's nodes summed by group: by op family, or by the stage of the network the node
// belongs to (IGEV's feature net, cost volume, update loop...; DAv2's encoder and head).
#include <map>
#include <string>
#include <vector>

#include "cogstereo/executor.hpp"

namespace cogstereo::bench {

// What one group of nodes took in a profiled run: their GPU time, work and bytes summed.
struct GroupTime {
  std::string name;
  int nodes = 0;
  double ms = 0, gflop = 0, gbytes = 0;
};

// The groups as a list, most time first.
std::vector<GroupTime> slowestFirst(const std::map<std::string, GroupTime>& groups);

std::vector<GroupTime> familyTimes(const std::vector<NodeTiming>& nodes);  // by op, slowest first

// The stage a node belongs to, from the name its builder gave it (runtime/models/): family is
// the network's, "dav2", "igev" or "cogstereo".
std::string stageOf(const std::string& family, const std::string& node);
std::vector<GroupTime> stageTimes(const std::string& family, const std::vector<NodeTiming>& nodes);  // slowest first

}  // namespace cogstereo::bench
