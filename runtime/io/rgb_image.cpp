// Image8 (BGR, OpenCV's order) to and from the RGB order most other libraries use.
#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo {

Image8 image8FromRgb(const unsigned char* rgb, int height, int width, size_t rowStride) {
  if (height <= 0 || width <= 0 || rowStride < static_cast<size_t>(width) * 3)
    throw Error(ErrorKind::InvalidArgument, "RGB image of " + std::to_string(width) + "x" + std::to_string(height) +
                                                " with rows " + std::to_string(rowStride) +
                                                " bytes apart; expected a positive size and rows of 3 bytes a pixel");
  Image8 image{height, width, std::vector<unsigned char>(static_cast<size_t>(height) * width * 3)};
  for (int y = 0; y < height; ++y) {
    const unsigned char* row = rgb + y * rowStride;
    unsigned char* out = image.bgr.data() + static_cast<size_t>(y) * width * 3;
    for (int x = 0; x < width; ++x) {
      out[3 * x + 0] = row[3 * x + 2];
      out[3 * x + 1] = row[3 * x + 1];
      out[3 * x + 2] = row[3 * x + 0];
    }
  }
  return image;
}

std::vector<unsigned char> rgbBytes(const Image8& image) {
  std::vector<unsigned char> rgb(image.bgr.size());
  for (size_t i = 0; i + 2 < rgb.size(); i += 3) {
    rgb[i + 0] = image.bgr[i + 2];
    rgb[i + 1] = image.bgr[i + 1];
    rgb[i + 2] = image.bgr[i + 0];
  }
  return rgb;
}

}  // namespace cogstereo
