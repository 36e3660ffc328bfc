#pragma once
// The comparison rules every kernel check uses: a tolerance with NaN and Inf always a
// violation, element-wise float equality, and identical bits.
#include <cstdint>
#include <string>

#include "cogstereo/tensor.hpp"

namespace cogstereo::check {

// |a - b| <= atol + rtol * |b|.
struct Tolerance {
  double atol = 1e-5, rtol = 1e-5;
};

struct Comparison {
  double maxAbs = 0.0, maxRel = 0.0;
  int64_t maxUlp = 0;      // units in the last place between the two floats, over finite pairs
  int64_t violations = 0;  // -1: the shapes differ
  int64_t firstBad = -1;
  std::string str() const;
};

// a is the kernel's result, b the reference.
Comparison compare(const HostTensor& a, const HostTensor& b, Tolerance tol);
// Elements where a != b as floats (-0 == +0, NaN never equal); -1 when the sizes differ.
int64_t mismatches(const HostTensor& a, const HostTensor& b);
// Identical bits, element by element.
bool sameBits(const HostTensor& a, const HostTensor& b);
bool allFinite(const HostTensor& t);
// How many representable floats lie between a and b (0 when equal, -0 == +0).
int64_t ulpDistance(float a, float b);

}  // namespace cogstereo::check
