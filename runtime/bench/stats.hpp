#pragma once
// Summaries of repeated measurements: min, median, p90, max, mean and standard deviation, and
// the spread (max / min) that says whether the machine was steady while they were taken.
#include <string>
#include <vector>

namespace cogstereo::bench {

struct Summary {
  int count = 0;
  double min = 0, median = 0, p90 = 0, max = 0, mean = 0, stddev = 0;
  double spread() const { return min > 0 ? max / min : 0.0; }
};

// Throws cogstereo::Error for no samples. p90 is the nearest-rank 90th percentile.
Summary summarize(std::vector<double> samples);

// A warning when max / min exceeds 1.1 (this project's machines drift by up to 1.4x within an
// hour: such a spread says to rerun, alternate or report the range); "" otherwise.
std::string spreadWarning(const Summary& s, const std::string& what);

}  // namespace cogstereo::bench
