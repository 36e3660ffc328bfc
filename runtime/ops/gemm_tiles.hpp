#pragma once
// Register-blocking tiles of the implicit-GEMM kernels (conv_gemm, conv_transpose_gemm),
// measured on lavapipe with bench/kernel_bench.cpp.
#include <algorithm>
#include <cstdint>

#include "cogstereo/context.hpp"

namespace cogstereo::ops {

struct GemmTiles {
  uint32_t LM, LN;   // workgroup: LM pixel blocks along x, LN channel blocks along y
  uint32_t TM, TN4;  // per invocation: TM pixels x TN4 vec4 of output channels
};

inline GemmTiles gemmTiles(int64_t cout4, const DeviceInfo& device) {
  GemmTiles t{1, 1, 8, 4};
  // Narrow layers would waste most of a 128-channel tile.
  t.TN4 = static_cast<uint32_t>(std::min<int64_t>(4, cout4));
  // Channel blocks only as many as the layer is wide. lavapipe runs x in its 8 SIMD lanes and
  // gains nothing from more (16 costs on the 3x3 conv); GPUs get 64-invocation workgroups.
  while (t.LN < 8 && t.LN * t.TN4 < cout4) t.LN *= 2;
  t.LM = device.isCpu() ? 8 : 64 / t.LN;
  return t;
}

}  // namespace cogstereo::ops
