#pragma once
// Where the time of one stereo run went, collected from the model's progress callbacks, and
// written as JSON (--json).
#include <chrono>
#include <string>
#include <vector>

namespace cogstereo::cli {

struct RunTimings {
  std::string model, device;
  int width = 0, height = 0, iterations = 0;
  double loadCompileMs = 0.0, inferenceMs = 0.0;
  // Wall time of each submission between progress marks: "start to iteration 1" (features,
  // volumes, the first iteration), "iteration k", "after iteration N" (upsampling, download).
  std::vector<std::pair<std::string, double>> stages;
};

// Turns progress callbacks into RunTimings::stages.
class StageClock {
 public:
  StageClock() : last_(std::chrono::steady_clock::now()) {}
  void iterationDone(int done, RunTimings& timings);
  void finish(RunTimings& timings);

 private:
  std::chrono::steady_clock::time_point last_;
  int marks_ = 0;
};

void writeTimingsJson(const std::string& path, const RunTimings& timings);

}  // namespace cogstereo::cli
