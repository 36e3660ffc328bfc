#pragma once
// A model benchmark's outputs: the table on the terminal, JSON (with the device, driver,
// commit and settings, what --compare reads back), a CSV of its nodes, and the side-by-side
// comparison of saved runs (two drivers, two devices, two commits).
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "bench/model_bench.hpp"
#include "bench/peaks.hpp"

namespace cogstereo::bench {

// What one op family took in a profiled run: its nodes' GPU time, work and bytes summed.
struct FamilyTime {
  std::string op;
  int nodes = 0;
  double ms = 0, gflop = 0, gbytes = 0;
};
std::vector<FamilyTime> familyTimes(const std::vector<NodeTiming>& nodes);  // slowest first

void printModel(std::FILE* out, const ModelBenchResult& r, int topNodes);
void printPeaks(std::FILE* out, const Peaks& p, const std::string& device);
void printAb(std::FILE* out, const AbResult& r);
std::string abJson(const AbResult& r, const ModelBenchOptions& o);
std::string peaksJson(const Peaks& p, const std::string& device, const std::string& driver);
std::string modelJson(const ModelBenchResult& r, const ModelBenchOptions& o);
void writeNodesCsv(const std::string& path, const ModelBenchResult& r);

// Saved runs side by side: latency, compile times, throughput, memory and each op family's time,
// each with its ratio to the first file's. Throws cogstereo::Error naming a file that is not a
// `cogstereo bench model --json` output.
void printComparison(std::FILE* out, const std::vector<std::string>& jsonPaths);

}  // namespace cogstereo::bench
