#include "bench/stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cogstereo/error.hpp"

namespace cogstereo::bench {

Summary summarize(std::vector<double> samples) {
  if (samples.empty()) throw Error(ErrorKind::InvalidArgument, "no measurements to summarise");
  std::sort(samples.begin(), samples.end());
  Summary s;
  s.count = static_cast<int>(samples.size());
  s.min = samples.front();
  s.max = samples.back();
  const size_t n = samples.size();
  s.median = n % 2 ? samples[n / 2] : 0.5 * (samples[n / 2 - 1] + samples[n / 2]);
  s.p90 = samples[static_cast<size_t>(std::ceil(0.9 * static_cast<double>(n))) - 1];
  for (double v : samples) s.mean += v / static_cast<double>(n);
  for (double v : samples) s.stddev += (v - s.mean) * (v - s.mean) / static_cast<double>(n);
  s.stddev = std::sqrt(s.stddev);
  return s;
}

std::string spreadWarning(const Summary& s, const std::string& what) {
  if (s.count < 2 || s.spread() <= 1.1) return "";
  char text[200];
  std::snprintf(text, sizeof text,
                "warning: %s spread %.2fx (min %.3f, max %.3f over %d runs): the machine was not steady; "
                "report the range, or rerun alternating",
                what.c_str(), s.spread(), s.min, s.max, s.count);
  return text;
}

}  // namespace cogstereo::bench
