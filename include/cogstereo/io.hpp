#pragma once
// Image, disparity, calibration and point-cloud files, in the core library: no OpenCV. PNG
// outputs (KITTI disparity, colour-mapped maps) are in cogstereo_tools (disparity_png.hpp).
#include <cstdint>
#include <optional>
#include <functional>
#include <string>
#include <vector>

#include "cogstereo/tensor.hpp"

namespace cogstereo {

// An 8-bit image as H x W x 3 bytes, BGR order (OpenCV's), whatever the file held, because the
// networks expect 8-bit ranges: 16-bit images are scaled to 0..255, grey and alpha images become
// 3 channels, a PFM image (Pf grey or PF colour) is read as float, clamped to 0..255 and rounded.
// PNG, JPEG, BMP (uncompressed, not 16-bit) through stb_image, binary PGM/PPM and PFM through
// our own readers; lossless files give exactly the pixels OpenCV's imread gave, JPEG may differ
// by a few levels (README, Images). Throws Error(Io) naming the file when it is missing, empty, a
// directory, not an image or damaged, Error(Unsupported) naming the format for TIFF, plain-text
// PGM/PPM, PBM, PAM, RLE-compressed and 16-bit BMP.
struct Image8 {
  int height = 0, width = 0;
  std::vector<unsigned char> bgr;
};
Image8 readImage8(const std::string& path);
// An Image8 from interleaved 8-bit RGB rows (numpy's H x W x 3, PIL's "RGB"), rowStride bytes
// apart, and back.
Image8 image8FromRgb(const unsigned char* rgb, int height, int width, size_t rowStride);
std::vector<unsigned char> rgbBytes(const Image8& image);

// Single-channel float maps as Middlebury-style PFM ("Pf", bottom row first, little endian).
// map: {1, 1, H, W}. readPfm rejects colour ("PF") files: a disparity map has one channel.
void writePfm(const std::string& path, const HostTensor& map);
HostTensor readPfm(const std::string& path);

// A rectified stereo camera: focal length and principal point in pixels, baseline in any unit
// (the point cloud's unit: Middlebury mm, KITTI m), and the x difference of the two principal
// points (doffs, Middlebury's calib.txt). cx, cy unset: the image centre.
struct StereoCamera {
  double focal = 0.0, baseline = 0.0, doffs = 0.0;
  std::optional<double> cx, cy;
};
// Middlebury calib.txt (cam0=[f 0 cx; 0 f cy; 0 0 1], doffs=, baseline=) or a KITTI
// calib_cam_to_cam.txt (P_rect_02 / P_rect_03, or a per-frame calib with P2 / P3): f, cx, cy from
// the left projection, baseline = (tx_left - tx_right) / f. Throws Error naming the file and key.
StereoCamera readStereoCalib(const std::string& path);
// Throws Error(InvalidArgument) unless focal and baseline are positive and finite, and cx, cy and
// doffs finite.
void checkStereoCamera(const StereoCamera& camera);

// A binary little-endian PLY of the points the disparity sees: Z = f * B / (d + doffs),
// X = (x - cx) * Z / f, Y = (y - cy) * Z / f, coloured from the left image; pixels whose d is not
// finite or <= 0 (or d + doffs <= 0) are skipped. Properties: float x y z, uchar red green blue.
// Returns how many points were written.
int64_t writePly(const std::string& path, const HostTensor& disparity, const Image8& left, const StereoCamera& camera);

// Calls write(partial) with a hidden name beside `path` that keeps its extension (image writers
// choose the format by it), then renames the result to `path`: a file that exists is complete,
// however the writing process ended (a killed cluster task reruns over what it finished).
void writeAtomically(const std::string& path, const std::function<void(const std::string& partial)>& write);
// `text` as the file `path`, through writeAtomically.
void writeTextAtomically(const std::string& path, const std::string& text);

}  // namespace cogstereo
