#pragma once
// Image and disparity/depth files: what the command line reads and writes.
#include <string>

#include "cogstereo/tensor.hpp"

namespace cogstereo {

// An 8-bit image as H x W x 3 bytes, BGR order (OpenCV's), whatever the file held: 16-bit
// images are scaled to 8 bits, grey and alpha images become 3 channels. PNG, JPEG, PPM/PGM,
// BMP, TIFF. Throws Error(Io) naming the file when it cannot be read.
struct Image8 {
  int height = 0, width = 0;
  std::vector<unsigned char> bgr;
};
Image8 readImage8(const std::string& path);

// Single-channel float maps as Middlebury-style PFM ("Pf", bottom row first, little endian).
// map: {1, 1, H, W}.
void writePfm(const std::string& path, const HostTensor& map);
HostTensor readPfm(const std::string& path);

// A colour-mapped PNG of a map, scaled from its minimum (dark) to its maximum (bright).
void writeColorPng(const std::string& path, const HostTensor& map);

}  // namespace cogstereo
