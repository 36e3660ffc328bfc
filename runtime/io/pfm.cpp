// PFM files: single-channel maps written and read, and grey or colour PFM images read.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>

#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"
#include "io/pfm_image.hpp"

namespace cogstereo {

void writePfm(const std::string& path, const HostTensor& map) {
  if (map.shape.n != 1 || map.shape.c != 1 || map.shape.isVolume() ||
      static_cast<int64_t>(map.data.size()) != map.shape.numel())
    throw Error(ErrorKind::InvalidArgument,
                "cannot write '" + path + "': expected a 1x1xHxW map, got " + map.shape.str());
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
  const int64_t h = map.shape.h, w = map.shape.w;
  f << "Pf\n" << w << " " << h << "\n-1\n";  // negative scale: little endian
  for (int64_t y = h - 1; y >= 0; --y)
    f.write(reinterpret_cast<const char*>(&map.data[static_cast<size_t>(y * w)]), static_cast<std::streamsize>(w * 4));
  if (!f) throw Error(ErrorKind::Io, "writing '" + path + "' failed");
}

PfmImage readPfmImage(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(ErrorKind::Io, "cannot read '" + path + "'");
  auto bad = [&](const std::string& what) {
    throw Error(ErrorKind::InvalidArgument, "'" + path + "' is not a valid PFM file: " + what);
  };
  std::string magic;
  f >> magic;
  if (magic != "Pf" && magic != "PF") bad("expected a \"Pf\" or \"PF\" header");
  int64_t w = 0, h = 0;
  if (!(f >> w >> h)) bad("the size after \"" + magic + "\" is not two integers");
  constexpr int64_t kMaxSide = 1 << 20;
  if (w < 1 || h < 1 || w > kMaxSide || h > kMaxSide)
    bad("the size is " + std::to_string(w) + "x" + std::to_string(h) + ", expected 1 to " + std::to_string(kMaxSide) +
        " a side");
  double scale = 0;
  if (!(f >> scale) || scale == 0 || !std::isfinite(scale))
    bad("the scale is not a non-zero number (its sign gives the byte order)");
  f.get();  // the single whitespace byte before the data
  PfmImage img;
  img.height = h;
  img.width = w;
  img.channels = magic == "PF" ? 3 : 1;
  const int64_t row = w * img.channels;
  // Checked before allocating: a header may declare far more than the file holds.
  const int64_t expected = h * row * 4, start = static_cast<int64_t>(f.tellg());
  f.seekg(0, std::ios::end);
  const int64_t found = static_cast<int64_t>(f.tellg()) - start;
  f.seekg(start);
  if (found < expected)
    throw Error(ErrorKind::InvalidArgument, "'" + path + "' is truncated: expected " + std::to_string(w) + "x" +
                                                std::to_string(h) + "x" + std::to_string(img.channels) + " floats (" +
                                                std::to_string(expected) + " bytes), found " +
                                                std::to_string(std::max<int64_t>(found, 0)) + " bytes");
  img.values.resize(static_cast<size_t>(h * row));
  for (int64_t y = h - 1; y >= 0; --y)  // PFM stores the bottom row first
    f.read(reinterpret_cast<char*>(&img.values[static_cast<size_t>(y * row)]), static_cast<std::streamsize>(row * 4));
  if (!f) throw Error(ErrorKind::Io, "reading '" + path + "' failed");
  if (scale > 0)  // big endian
    for (float& v : img.values) {
      const uint32_t u = std::bit_cast<uint32_t>(v);
      v = std::bit_cast<float>((u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24));
    }
  return img;
}

HostTensor readPfm(const std::string& path) {
  PfmImage img = readPfmImage(path);
  if (img.channels != 1)
    throw Error(ErrorKind::InvalidArgument,
                "'" + path + "' is a colour PFM (\"PF\"); a disparity map has one channel (\"Pf\")");
  return HostTensor(Shape{1, 1, img.height, img.width}, std::move(img.values));
}

}  // namespace cogstereo
