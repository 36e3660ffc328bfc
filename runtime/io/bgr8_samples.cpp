// Decoded samples to readImage8's 8-bit BGR.
#include <cstddef>

#include "io/image_decoders.hpp"

namespace cogstereo {

namespace {

uint8_t to8(uint8_t v) { return v; }
// round(v / 257), exactly what OpenCV's convertTo(CV_8U, 1 / 257.0) gives for every v (no value
// lies halfway: v = 257 k + r rounds down for r <= 128 and up for r >= 129).
uint8_t to8(uint16_t v) { return static_cast<uint8_t>((v + 128u) / 257u); }

template <class Sample>
Image8 toBgr8(const Sample* samples, int height, int width, int channels) {
  Image8 img;
  img.height = height;
  img.width = width;
  const size_t pixels = static_cast<size_t>(height) * width;
  img.bgr.resize(pixels * 3);
  for (size_t i = 0; i < pixels; ++i) {
    const Sample* s = samples + i * channels;
    unsigned char* d = &img.bgr[i * 3];
    if (channels <= 2) {  // grey, or grey and alpha
      d[0] = d[1] = d[2] = to8(s[0]);
    } else {  // RGB, or RGBA
      d[0] = to8(s[2]);
      d[1] = to8(s[1]);
      d[2] = to8(s[0]);
    }
  }
  return img;
}

}  // namespace

Image8 bgr8FromSamples(const uint8_t* samples, int height, int width, int channels) {
  return toBgr8(samples, height, width, channels);
}

Image8 bgr8FromSamples(const uint16_t* samples, int height, int width, int channels) {
  return toBgr8(samples, height, width, channels);
}

}  // namespace cogstereo
