#pragma once
// IEEE binary16 from and to float on the host, for weights uploaded as fp16 (Precision::FP16)
// and for tests. Rounds to nearest, ties to even, as the GPU's packHalf2x16 does on the devices
// we run; overflow gives infinity, NaN stays NaN.
#include <cstdint>
#include <span>
#include <vector>

namespace cogstereo::graph {

uint16_t floatToHalf(float f);
float halfToFloat(uint16_t h);
std::vector<uint16_t> floatsToHalves(std::span<const float> values);

}  // namespace cogstereo::graph
