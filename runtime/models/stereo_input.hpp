#pragma once
// The stereo networks' inputs "left" and "right" {1, 3, H, W}, padded as upstream's InputPadder
// (divis_by=32) pads them: replicate to multiples of 32, the odd pixel at the bottom / right;
// and the crop of a full-resolution output back to H x W.
#include "cogstereo/graph.hpp"

namespace cogstereo::models {

struct StereoInput {
  TensorRef left, right;  // padded
  int64_t height = 0, width = 0;
  int top = 0, leftPad = 0;  // where the input sits in the padded image
  int64_t paddedWidth = 0;

  // x at the padded size, back to the input's.
  TensorRef crop(Graph& g, TensorRef x, const std::string& name) const;
};

StereoInput stereoInput(Graph& g, int64_t height, int64_t width);

}  // namespace cogstereo::models
