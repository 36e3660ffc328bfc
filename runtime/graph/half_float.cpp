#include "graph/half_float.hpp"

#include <bit>

namespace cogstereo::graph {

uint16_t floatToHalf(float f) {
  const uint32_t x = std::bit_cast<uint32_t>(f);
  const uint32_t sign = (x >> 16) & 0x8000u;
  const uint32_t absBits = x & 0x7fffffffu;
  if (absBits > 0x7f800000u) return static_cast<uint16_t>(sign | 0x7e00u);   // NaN, quiet
  if (absBits >= 0x477ff000u) return static_cast<uint16_t>(sign | 0x7c00u);  // rounds past 65504: inf
  if (absBits >= 0x38800000u) {  // normal in half: rebias the exponent, round the 13 dropped bits
    const uint32_t mantissaOdd = (absBits >> 13) & 1u;
    return static_cast<uint16_t>(sign | ((absBits - 0x38000000u + 0xfffu + mantissaOdd) >> 13));
  }
  if (absBits < 0x33000000u) return static_cast<uint16_t>(sign);  // below half the smallest subnormal
  // Subnormal in half: the value in units of 2^-24, rounded to nearest even.
  const uint32_t exponent = absBits >> 23;
  const uint32_t mantissa = (absBits & 0x7fffffu) | 0x800000u;
  const uint32_t shift = 126u - exponent;  // 14..24: mantissa * 2^(exponent - 150) / 2^-24
  const uint32_t kept = mantissa >> shift;
  const uint32_t rest = mantissa & ((1u << shift) - 1u), half = 1u << (shift - 1u);
  const uint32_t rounded = kept + (rest > half || (rest == half && (kept & 1u)) ? 1u : 0u);
  return static_cast<uint16_t>(sign | rounded);
}

float halfToFloat(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exponent = (h >> 10) & 0x1fu, mantissa = h & 0x3ffu;
  if (exponent == 0x1fu) return std::bit_cast<float>(sign | 0x7f800000u | (mantissa << 13));
  if (exponent != 0) return std::bit_cast<float>(sign | ((exponent + 112u) << 23) | (mantissa << 13));
  // Zero or subnormal: mantissa * 2^-24, exact in float.
  const float magnitude = static_cast<float>(mantissa) * 5.9604644775390625e-8f;
  return sign ? -magnitude : magnitude;
}

std::vector<uint16_t> floatsToHalves(std::span<const float> values) {
  std::vector<uint16_t> out(values.size());
  for (size_t i = 0; i < values.size(); ++i) out[i] = floatToHalf(values[i]);
  return out;
}

}  // namespace cogstereo::graph
