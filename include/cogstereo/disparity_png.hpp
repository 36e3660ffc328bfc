#pragma once
// Disparity and depth maps as PNG files: KITTI's 16-bit disparity format, colour-mapped
// pictures with their scale, and the stereo panel. Part of cogstereo_tools, which writes them
// through OpenCV; the core library (cogstereo) writes maps as PFM (io.hpp).
#include <array>
#include <optional>
#include <string>

#include "cogstereo/io.hpp"
#include "cogstereo/tensor.hpp"

namespace cogstereo {

// Turbo (Google's perceptually ordered rainbow) for disparity and depth, where near and far must
// be told apart; Inferno (matplotlib's, black to pale yellow) for magnitudes such as uncertainty.
enum class ColourMap { Turbo, Inferno };
const char* colourMapName(ColourMap map);
// The colour at t in [0, 1] (clamped; NaN is 0) as {red, green, blue}: the table's entry
// round(255 t).
std::array<unsigned char, 3> colourAt(ColourMap map, double t);

// A colour-mapped PNG of a map, its minimum at the colour map's start and its maximum at its
// end, with a colour bar on the right labelled with both and the middle, and `label` (the unit)
// above it. NaN and infinite values are black and do not stretch the range.
void writeColorPng(const std::string& path, const HostTensor& map, ColourMap colours = ColourMap::Turbo,
                   const std::string& label = "");

// One stereo result at a glance: the left image (titled `title`), the disparity (Turbo, with its
// scale), its error against the ground truth (+inf = none; pixels off by more than badThreshold
// in red) with their share, and the uncertainty (Inferno) where the model has one. Tiles wider
// than 480 pixels are scaled down.
struct StereoPanel {
  Image8 left;
  HostTensor disparity, groundTruth;
  std::optional<HostTensor> uncertainty;
  std::string title = "left image";
  double badThreshold = 2.0;
};
void writeStereoPanel(const std::string& path, const StereoPanel& panel);

// KITTI's disparity PNG: 16-bit grey, round(disparity * 256) clamped to 65535, and 0 for an
// invalid pixel (non-finite, or a disparity that rounds to 0 or below). The reader returns
// {1, 1, H, W} disparities with +inf where the file holds 0 (Middlebury's "no ground truth").
void writeKittiPng(const std::string& path, const HostTensor& disparity);
HostTensor readKittiPng(const std::string& path);

}  // namespace cogstereo
