#pragma once
// Disparity and depth maps as PNG files: KITTI's 16-bit disparity format and a colour-mapped
// picture. Part of cogstereo_tools, which writes them through OpenCV; the core library
// (cogstereo) writes maps as PFM (io.hpp).
#include <string>

#include "cogstereo/tensor.hpp"

namespace cogstereo {

// A colour-mapped PNG of a map, scaled from its minimum (dark) to its maximum (bright); NaN
// and infinite values do not stretch the range.
void writeColorPng(const std::string& path, const HostTensor& map);

// KITTI's disparity PNG: 16-bit grey, round(disparity * 256) clamped to 65535, and 0 for an
// invalid pixel (non-finite, or a disparity that rounds to 0 or below). The reader returns
// {1, 1, H, W} disparities with +inf where the file holds 0 (Middlebury's "no ground truth").
void writeKittiPng(const std::string& path, const HostTensor& disparity);
HostTensor readKittiPng(const std::string& path);

}  // namespace cogstereo
