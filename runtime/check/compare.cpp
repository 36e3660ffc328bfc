#include "check/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace cogstereo::check {

std::string Comparison::str() const {
  if (violations < 0) return "the shapes differ";
  return "max abs " + std::to_string(maxAbs) + ", max rel " + std::to_string(maxRel) + ", max ulp " +
         std::to_string(maxUlp) + ", " + std::to_string(violations) + " violations (first at " +
         std::to_string(firstBad) + ")";
}

Comparison compare(const HostTensor& a, const HostTensor& b, Tolerance tol) {
  Comparison c;
  if (!(a.shape == b.shape) || a.data.size() != b.data.size()) {
    c.violations = -1;
    return c;
  }
  for (size_t i = 0; i < a.data.size(); ++i) {
    const double x = a.data[i], y = b.data[i];
    const double d = std::fabs(x - y);
    const bool bad = !std::isfinite(x) || d > tol.atol + tol.rtol * std::fabs(y);
    if (std::isfinite(d)) {
      c.maxAbs = std::max(c.maxAbs, d);
      if (y != 0.0) c.maxRel = std::max(c.maxRel, d / std::fabs(y));
      c.maxUlp = std::max(c.maxUlp, ulpDistance(a.data[i], b.data[i]));
    }
    if (bad) {
      if (c.firstBad < 0) c.firstBad = static_cast<int64_t>(i);
      ++c.violations;
    }
  }
  return c;
}

int64_t mismatches(const HostTensor& a, const HostTensor& b) {
  if (a.data.size() != b.data.size()) return -1;
  int64_t n = 0;
  for (size_t i = 0; i < a.data.size(); ++i) n += !(a.data[i] == b.data[i]);
  return n;
}

bool sameBits(const HostTensor& a, const HostTensor& b) {
  return a.shape == b.shape && a.data.size() == b.data.size() &&
         std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)) == 0;
}

bool allFinite(const HostTensor& t) {
  return std::all_of(t.data.begin(), t.data.end(), [](float v) { return std::isfinite(v); });
}

int64_t ulpDistance(float a, float b) {
  // Floats ordered as integers: flip the negative half so that the integer line runs through
  // -max .. -0 == +0 .. +max, then the distance is the difference.
  const auto ordered = [](float v) {
    int32_t i;
    std::memcpy(&i, &v, sizeof i);
    return i < 0 ? static_cast<int64_t>(INT32_MIN) - i : static_cast<int64_t>(i);
  };
  return std::llabs(ordered(a) - ordered(b));
}

}  // namespace cogstereo::check
