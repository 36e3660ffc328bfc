#pragma once
// Where each output row or column of a resize reads, exactly as PyTorch 1.13's CPU kernels
// compute it. Both the GPU plan (as a table) and the C++ reference use these taps.
#include <cstdint>
#include <vector>

#include "cogstereo/graph.hpp"

namespace cogstereo::ops {

struct ResizeTap {
  int64_t i0 = 0, i1 = 0;      // source indices
  float w0 = 1.0f, w1 = 0.0f;  // their weights (nearest: i0 with weight 1)
};

// One axis, in -> out:
//  * bilinear, align_corners=True: scale = float(in - 1) / float(out - 1) in fp32 (0 when out
//    is 1); src = double(scale) * dst in double (at::acc_type<float, false>); i0 = trunc(src),
//    i1 = i0 + 1 clamped to in - 1, w1 = float(src - i0), w0 = 1 - w1 in fp32. out == in copies.
//    Computing src in fp32 instead moves w1 by up to half an ulp of src (1.5e-5 at 296 -> 518);
//    PyTorch's weights differ from that in 91% of the columns for 49 -> 98, 98% for 296 -> 518.
//  * nearest: src = min(floor(float(dst) * (float(in) / float(out))), in - 1), all fp32. This
//    differs from the exact floor(dst * in / out) for about 2% of the size pairs up to 200 -> 400.
std::vector<ResizeTap> resizeTaps(int64_t in, int64_t out, ResizeMode mode);

}  // namespace cogstereo::ops
