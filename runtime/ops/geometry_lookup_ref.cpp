// Plain C++ reference of IGEV's geometry encoding lookup (and, without the volume, of
// RAFT-Stereo's correlation lookup): the two pyramids are built
// explicitly, level by level, the way PyTorch's avg_pool1d pools them, and then sampled with
// zero-padded linear interpolation; the kernel pools on the fly and must agree bit for bit.
#include <cmath>
#include <vector>

#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

namespace {

using Pyramid = std::vector<std::vector<float>>;  // level -> values

Pyramid pool(std::vector<float> base, int levels) {
  Pyramid p{std::move(base)};
  for (int i = 1; i < levels; ++i) {
    const std::vector<float>& prev = p.back();
    std::vector<float> next(prev.size() / 2);
    for (size_t k = 0; k < next.size(); ++k) next[k] = (prev[2 * k] + prev[2 * k + 1]) / 2.0f;
    p.push_back(std::move(next));
  }
  return p;
}

float lerpZeroPad(const std::vector<float>& v, float pos) {
  const float l = std::floor(pos);
  const float f = pos - l;
  const int64_t length = static_cast<int64_t>(v.size());
  // Clamped before the conversion so that a wild disparity stays defined; both taps read 0 then.
  const int64_t i = static_cast<int64_t>(std::fmax(-2.0f, std::fmin(l, static_cast<float>(length) + 1.0f)));
  const auto tap = [&](int64_t k) { return k >= 0 && k < length ? v[static_cast<size_t>(k)] : 0.0f; };
  return tap(i) * (1.0f - f) + tap(i + 1) * f;
}

}  // namespace

HostTensor referenceGeometryLookup(const HostTensor* geo, const HostTensor& corr, const HostTensor& disp, int levels,
                                   int radius) {
  Shape s = disp.shape;  // N, H, W; the volume's groups and depth, none without one
  s.c = geo ? geo->shape.c : 0;
  s.d = geo ? geo->shape.d : 1;
  const int64_t taps = 2 * radius + 1;
  HostTensor out({s.n, levels * taps * (s.c + 1), s.h, s.w});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t y = 0; y < s.h; ++y)
      for (int64_t x = 0; x < s.w; ++x) {
        std::vector<Pyramid> geoPyramids;
        for (int64_t c = 0; c < s.c; ++c) {
          std::vector<float> line(static_cast<size_t>(s.d));
          for (int64_t z = 0; z < s.d; ++z) line[static_cast<size_t>(z)] = geo->at(n, c, z, y, x);
          geoPyramids.push_back(pool(std::move(line), levels));
        }
        std::vector<float> row(static_cast<size_t>(s.w));
        for (int64_t x2 = 0; x2 < s.w; ++x2) row[static_cast<size_t>(x2)] = corr.at(n, x2, y, x);
        const Pyramid corrPyramid = pool(std::move(row), levels);

        const float d = disp.at(n, 0, y, x);
        int64_t channel = 0;
        for (int i = 0; i < levels; ++i) {
          const float scale = static_cast<float>(1 << i);
          for (int64_t c = 0; c < s.c; ++c)
            for (int64_t t = 0; t < taps; ++t)
              out.at(n, channel++, y, x) = lerpZeroPad(geoPyramids[static_cast<size_t>(c)][static_cast<size_t>(i)],
                                                       d / scale + static_cast<float>(t - radius));
          for (int64_t t = 0; t < taps; ++t)
            out.at(n, channel++, y, x) =
                lerpZeroPad(corrPyramid[static_cast<size_t>(i)],
                            (static_cast<float>(x) / scale - d / scale) + static_cast<float>(t - radius));
        }
      }
  return out;
}

HostTensor referenceGeometryLookupNode(const ReferenceNode& r) {
  const auto& a = r.attrs<GeometryLookupAttrs>();
  if (r.inputCount() == 2) return referenceGeometryLookup(nullptr, r.in(0), r.in(1), a.levels, a.radius);
  return referenceGeometryLookup(&r.in(0), r.in(1), r.in(2), a.levels, a.radius);
}

}  // namespace cogstereo::ops
