#pragma once
// The host-side parts of Depth-Anything-V2: its input preprocessing and the positional-
// embedding table for a patch grid, both computed once per image size.
#include <cstdint>
#include <utility>
#include <vector>

#include "cogstereo/io.hpp"
#include "cogstereo/tensor.hpp"

namespace cogstereo::models {

// Upstream's keep-aspect "lower_bound" resize: both sides >= inputSize, multiples of 14.
std::pair<int64_t, int64_t> dav2NetworkSize(int64_t h, int64_t w, int64_t inputSize);

// BGR 8-bit image -> {1, 3, H', W'} float32 exactly as upstream: RGB / 255 in float64, OpenCV's
// cubic resize on the float64 image (no clamp; ours, models/cubic_resize.hpp), ImageNet
// normalisation in float64.
HostTensor dav2Preprocess(const Image8& image, int64_t inputSize);

// DINOv2's table for a gridH x gridW patch grid from the pretrained G x G table
// ({1 + G*G, C} rows, class position first): bicubic (A = -0.75, align_corners=False) with
// scale-factor semantics, scale = (grid + 0.1) / G and src = (dst + 0.5) / scale - 0.5
// (models.md §3.9), in float64. A square grid of G x G returns the table as it is.
std::vector<float> dav2PositionTable(const std::vector<float>& pretrained, int64_t G, int64_t channels, int64_t gridH,
                                     int64_t gridW);

}  // namespace cogstereo::models
