// Plain C++ reference of reduce, in the shader's order: rows then columns, or channels from 0.
#include <algorithm>

#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

namespace {

HostTensor referenceReduce(const HostTensor& x, ReduceOp op, ReduceAxes axes) {
  const Shape& s = x.shape;
  const bool spatial = axes == ReduceAxes::Spatial, max = op == ReduceOp::Max;
  HostTensor y(spatial ? Shape{s.n, s.c, 1, 1} : Shape{s.n, 1, s.h, s.w});
  auto fold = [&](float acc, float v) { return max ? std::max(acc, v) : acc + v; };
  for (int64_t n = 0; n < s.n; ++n) {
    if (spatial) {
      for (int64_t c = 0; c < s.c; ++c) {
        float acc = x.at(n, c, 0, 0);
        for (int64_t k = 1; k < s.h * s.w; ++k) acc = fold(acc, x.at(n, c, k / s.w, k % s.w));
        y.at(n, c, 0, 0) = max ? acc : acc / static_cast<float>(s.h * s.w);
      }
      continue;
    }
    for (int64_t h = 0; h < s.h; ++h)
      for (int64_t w = 0; w < s.w; ++w) {
        float acc = x.at(n, 0, h, w);
        for (int64_t c = 1; c < s.c; ++c) acc = fold(acc, x.at(n, c, h, w));
        y.at(n, 0, h, w) = max ? acc : acc / static_cast<float>(s.c);
      }
  }
  return y;
}

}  // namespace

HostTensor referenceReduceNode(const ReferenceNode& r) {
  const auto& a = r.attrs<ReduceAttrs>();
  return referenceReduce(r.in(0), a.op, a.axes);
}

}  // namespace cogstereo::ops
