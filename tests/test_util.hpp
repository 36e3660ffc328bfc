#pragma once
// Shared test helpers: the process-wide Context (validation on), random and exact-arithmetic
// tensors, and the one comparison rule every kernel test uses.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>

#include "cogstereo/cogstereo.hpp"

namespace testutil {

using namespace cogstereo;

// The Context every test shares: validation layer on; main.cpp fails the run on any message.
Context& context();

inline HostTensor randomTensor(Shape s, uint32_t seed, float lo = -1.0f, float hi = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  HostTensor t(s);
  for (float& v : t.data) v = u(rng);
  return t;
}

// Small integers and halves: every product and partial sum is exact in fp32, so any
// summation order gives the same bits (uVkCompute's trick).
inline HostTensor exactTensor(Shape s, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(-4, 4);
  HostTensor t(s);
  for (float& v : t.data) v = static_cast<float>(u(rng)) * 0.5f;
  return t;
}

// |a - b| <= atol + rtol * |b|, with NaN and Inf in a always a violation.
struct Tolerance {
  double atol = 1e-5, rtol = 1e-5;
};

struct Comparison {
  double maxAbs = 0.0, maxRel = 0.0;
  int64_t violations = 0;
  int64_t firstBad = -1;
  std::string str() const {
    return "max abs " + std::to_string(maxAbs) + ", max rel " + std::to_string(maxRel) + ", " +
           std::to_string(violations) + " violations (first at " + std::to_string(firstBad) + ")";
  }
};

inline Comparison compare(const HostTensor& a, const HostTensor& b, Tolerance tol) {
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
    }
    if (bad) {
      if (c.firstBad < 0) c.firstBad = static_cast<int64_t>(i);
      ++c.violations;
    }
  }
  return c;
}

// Float equality element by element (-0 == +0), no NaN allowed.
inline int64_t mismatches(const HostTensor& a, const HostTensor& b) {
  if (a.data.size() != b.data.size()) return -1;
  int64_t n = 0;
  for (size_t i = 0; i < a.data.size(); ++i) n += !(a.data[i] == b.data[i]);
  return n;
}

// Identical bits, element by element.
inline bool sameBits(const HostTensor& a, const HostTensor& b) {
  return a.shape == b.shape && a.data.size() == b.data.size() &&
         std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)) == 0;
}

// Compiles with NaN-poisoned memory, so unwritten outputs show up as violations.
inline CompileOptions poisoned() {
  CompileOptions o;
  o.poisonMemory = true;
  return o;
}

// A 1x1 convolution that sums the channels of t. Its weights are zero on t's padding lanes, so
// NaN left there (poisoned memory a kernel did not overwrite) makes its output NaN: a check
// that the kernel writing t keeps the padding lanes zero.
inline TensorRef paddingProbe(Graph& g, TensorRef t, const std::string& name) {
  const int64_t c = g.shape(t).c;
  return g.conv2d(t, g.constant(name + ".ones", HostTensor({1, c, 1, 1}, 1.0f)), std::nullopt, {}, {}, name);
}

inline bool allFinite(const HostTensor& t) {
  for (float v : t.data)
    if (!std::isfinite(v)) return false;
  return true;
}

inline bool isLavapipe() { return context().device().driverId == 13 /* VK_DRIVER_ID_MESA_LLVMPIPE */; }

}  // namespace testutil
