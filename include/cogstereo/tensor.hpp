#pragma once
// Host-side tensors: 4-D NCHW float32, the form data takes when it enters or leaves a graph.
#include <cstdint>
#include <string>
#include <vector>

namespace cogstereo {

// Images are 4-D NCHW. A token matrix (M tokens of K features, batch B) is {B, K, 1, M}:
// features are channels, so a linear layer is a 1x1 convolution over it.
// A volume (IGEV's cost volumes) is 5-D NCDHW: `d` is its depth, 1 for everything else. It is
// last so that {n, c, h, w} still reads as an image; data order is n, c, d, h, w.
struct Shape {
  int64_t n = 1, c = 1, h = 1, w = 1;
  int64_t d = 1;

  int64_t numel() const { return n * c * d * h * w; }
  bool isVolume() const { return d != 1; }
  bool operator==(const Shape&) const = default;
  std::string str() const;  // "1x3x480x640", a volume "1x8x48x120x160" (N, C, D, H, W)
};

enum class DType { F32 };

struct HostTensor {
  Shape shape;
  std::vector<float> data;  // numel() floats, NCHW (NCDHW) order

  HostTensor() = default;
  explicit HostTensor(Shape s, float fill = 0.0f);
  HostTensor(Shape s, std::vector<float> values);  // values.size() must equal s.numel()

  float& at(int64_t n, int64_t c, int64_t h, int64_t w) { return data[index(n, c, h, w)]; }
  float at(int64_t n, int64_t c, int64_t h, int64_t w) const { return data[index(n, c, h, w)]; }
  int64_t index(int64_t n, int64_t c, int64_t h, int64_t w) const {
    return ((n * shape.c + c) * shape.d * shape.h + h) * shape.w + w;
  }
  // Volumes: element (n, c, z, y, x) with z the depth index.
  float& at(int64_t n, int64_t c, int64_t z, int64_t y, int64_t x) { return data[index(n, c, z, y, x)]; }
  float at(int64_t n, int64_t c, int64_t z, int64_t y, int64_t x) const { return data[index(n, c, z, y, x)]; }
  int64_t index(int64_t n, int64_t c, int64_t z, int64_t y, int64_t x) const {
    return (((n * shape.c + c) * shape.d + z) * shape.h + y) * shape.w + x;
  }
};

}  // namespace cogstereo
