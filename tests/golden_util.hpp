#pragma once
// Reading the PyTorch reference's goldens (tests/data/*.safetensors, weights/make_goldens.py):
// the seeded weights are rebuilt by C++ from the key list in the metadata, the stages are
// compared with a tolerance relative to each stage's range.
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "test_util.hpp"

namespace testutil {

struct Golden {
  WeightStore store;
  std::string weightsPath;  // the seeded weights, rebuilt by C++; removed with the Golden
  Golden(WeightStore s, std::string p) : store(std::move(s)), weightsPath(std::move(p)) {}
  Golden(Golden&&) = default;
  ~Golden() {
    if (!weightsPath.empty()) std::filesystem::remove(weightsPath);
  }
};

// family: the converter's metadata "family" ("dav2", "igev").
inline Golden loadGolden(const std::string& name, const std::string& family) {
  WeightStore g(std::string(COGSTEREO_TEST_DATA) + "/" + name + ".safetensors");
  const std::string path =
      (std::filesystem::temp_directory_path() / ("cogstereo_" + name + "_" + std::to_string(::getpid()))).string();
  writeSeededWeightsOfGolden(path, std::stoull(g.metadataValue("seed")), g, family);
  return Golden(std::move(g), path);
}

inline HostTensor stage(const WeightStore& g, const std::string& name, Shape as) {
  const WeightInfo* info = g.find(name);
  REQUIRE_MESSAGE(info != nullptr, name);
  return g.hostTensor(name, info->shape, as);
}

// Compares with a tolerance relative to the reference's range (max |value|); returns max abs.
inline double checkStage(const std::string& name, const HostTensor& ours, const HostTensor& ref, double relOfRange) {
  double range = 0;
  for (float v : ref.data) range = std::max(range, double(std::fabs(v)));
  const Comparison c = compare(ours, ref, {relOfRange * range, 0.0});
  MESSAGE(name << ": max abs " << c.maxAbs << " (" << c.maxAbs / range << " of its range " << range << ")");
  CHECK_MESSAGE(c.violations == 0, name << ": " << c.str());
  return c.maxAbs;
}

inline Shape volumeShape(const std::vector<int64_t>& s) {  // [N, C, D, H, W]
  Shape v{s.at(0), s.at(1), s.at(3), s.at(4)};
  v.d = s.at(2);
  return v;
}

inline Shape imageShape(const std::vector<int64_t>& s) { return Shape{s.at(0), s.at(1), s.at(2), s.at(3)}; }

inline HostTensor goldenImage(const WeightStore& g, const std::string& name) {
  REQUIRE_MESSAGE(g.find(name) != nullptr, name);
  return stage(g, name, imageShape(g.find(name)->shape));
}

// Our {N, 3h, H, W} context conv output, channels [first, first + count): the reference keeps cz, cr, cq apart.
inline HostTensor channelSlice(const HostTensor& t, int64_t first, int64_t count) {
  HostTensor out(Shape{t.shape.n, count, t.shape.h, t.shape.w});
  for (int64_t c = 0; c < count; ++c)
    for (int64_t y = 0; y < t.shape.h; ++y)
      for (int64_t x = 0; x < t.shape.w; ++x) out.at(0, c, y, x) = t.at(0, first + c, y, x);
  return out;
}

// Our all-pairs correlation, channel x2 at (y, x1), as the reference's (b, h, x1, x2).
inline HostTensor correlationAsReference(const HostTensor& t) {
  const int64_t w = t.shape.w, h = t.shape.h;
  HostTensor out(Shape{1, h, w, w});
  for (int64_t y = 0; y < h; ++y)
    for (int64_t x1 = 0; x1 < w; ++x1)
      for (int64_t x2 = 0; x2 < w; ++x2) out.at(0, y, x1, x2) = t.at(0, x2, y, x1);
  return out;
}

}  // namespace testutil
