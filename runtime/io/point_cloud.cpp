// Point clouds from disparity by the pinhole model, as binary little-endian PLY.
#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>

#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo {

int64_t writePly(const std::string& path, const HostTensor& disparity, const Image8& left, const StereoCamera& camera) {
  checkStereoCamera(camera);
  const int64_t h = disparity.shape.h, w = disparity.shape.w;
  if (disparity.shape.n != 1 || disparity.shape.c != 1 || disparity.shape.isVolume())
    throw Error(ErrorKind::InvalidArgument,
                "cannot write '" + path + "': expected a 1x1xHxW disparity, got " + disparity.shape.str());
  if (left.height != h || left.width != w)
    throw Error(ErrorKind::InvalidArgument, "cannot write '" + path + "': the image is " + std::to_string(left.width) +
                                                "x" + std::to_string(left.height) + " but the disparity " +
                                                std::to_string(w) + "x" + std::to_string(h));
  const double cx = camera.cx.value_or((w - 1) / 2.0), cy = camera.cy.value_or((h - 1) / 2.0);
  static_assert(sizeof(float) == 4);
  constexpr size_t kPointBytes = 3 * 4 + 3;
  std::vector<char> body;
  body.reserve(static_cast<size_t>(h * w) * kPointBytes);
  int64_t points = 0;
  for (int64_t y = 0; y < h; ++y)
    for (int64_t x = 0; x < w; ++x) {
      const double d = disparity.at(0, 0, y, x);
      if (!std::isfinite(d) || d <= 0.0 || d + camera.doffs <= 0.0) continue;
      const double z = camera.focal * camera.baseline / (d + camera.doffs);
      const float xyz[3] = {static_cast<float>((x - cx) * z / camera.focal),
                            static_cast<float>((y - cy) * z / camera.focal), static_cast<float>(z)};
      const unsigned char* bgr = &left.bgr[static_cast<size_t>((y * w + x) * 3)];
      const char rgb[3] = {static_cast<char>(bgr[2]), static_cast<char>(bgr[1]), static_cast<char>(bgr[0])};
      const size_t at = body.size();
      body.resize(at + kPointBytes);
      std::memcpy(&body[at], xyz, 12);  // the host is little endian (x86, ARM), as the header says
      std::memcpy(&body[at + 12], rgb, 3);
      ++points;
    }
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
  f << "ply\nformat binary_little_endian 1.0\ncomment cogstereo disparity point cloud\nelement vertex " << points
    << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
       "property uchar blue\nend_header\n";
  f.write(body.data(), static_cast<std::streamsize>(body.size()));
  if (!f) throw Error(ErrorKind::Io, "writing '" + path + "' failed");
  return points;
}

}  // namespace cogstereo
