#pragma once
// The outputs of `cogstereo bench model` and `bench peaks`: the table on the terminal, JSON (with
// the device, driver, commit and settings: what --compare reads back) and CSV.
#include <cstdio>
#include <string>
#include <vector>

#include "bench/groups.hpp"
#include "bench/model_bench.hpp"
#include "bench/peaks.hpp"

namespace cogstereo::bench {

// The peaks as rows, in print order: JSON key, name, unit, summary (fp16 only where measured).
struct PeakFigure {
  std::string key, name, unit;
  Summary summary;
};
std::vector<PeakFigure> peakFigures(const Peaks& p);

void printModel(std::FILE* out, const ModelBenchResult& r, int topNodes);
void printPeaks(std::FILE* out, const Peaks& p, const std::string& device);
void printAb(std::FILE* out, const AbResult& r);
std::string abJson(const AbResult& r, const ModelBenchOptions& o);
std::string peaksJson(const Peaks& p, const std::string& device, const std::string& driver);
std::string modelJson(const ModelBenchResult& r, const ModelBenchOptions& o);
void writeNodesCsv(const std::string& path, const ModelBenchResult& r);
void writePeaksCsv(const std::string& path, const Peaks& p, const std::string& device, const std::string& driver);

}  // namespace cogstereo::bench
