#pragma once
// A progress bar on stderr, drawn only when stderr is a terminal and only once the work has
// run for a second: short runs and logs stay clean.
#include <chrono>
#include <cstdio>
#include <string>

namespace cogstereo::cli {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  // Where and when it draws, for the tests: `out`, if `terminal`, after `delaySeconds`.
  ProgressBar(std::string label, std::FILE* out, bool terminal, double delaySeconds);
  ~ProgressBar();  // ends the line if a bar was drawn
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void update(int done, int total);

 private:
  std::string label_;
  std::FILE* out_;
  bool terminal_;
  double delaySeconds_;
  std::chrono::steady_clock::time_point start_;
  bool drawn_ = false;
};

}  // namespace cogstereo::cli
