#pragma once
// Constants laid out for the implicit-GEMM kernels (conv_gemm, conv_transpose_gemm and their
// 3-D twins), so every convolution family packs its weights and bias one way.
#include <cstdint>
#include <vector>

#include "cogstereo/tensor.hpp"

namespace cogstereo::ops {

// Weight texel ((tap * cin4 + c4) * 4 + lane) * cout4 + n4, lane = input channel % 4, zero for
// padding channels; tap runs over (kz,) ky, kx. `w` is a conv weight {Cout, Cin, KH, KW} (depth
// KD for 3-D) or, when transposed, {Cin, Cout, KH, KW}.
std::vector<float> packGemmWeights(const HostTensor& w, bool transposed, int64_t cin4, int64_t cout4);

// A bias padded to whole texels; zeros when there is none.
std::vector<float> packBias(const HostTensor* bias, int64_t cout);

}  // namespace cogstereo::ops
