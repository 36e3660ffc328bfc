#include "ops/resize_taps.hpp"

#include <algorithm>
#include <cmath>

namespace cogstereo::ops {

std::vector<ResizeTap> resizeTaps(int64_t in, int64_t out, ResizeMode mode) {
  std::vector<ResizeTap> taps(static_cast<size_t>(out));
  for (int64_t d = 0; d < out; ++d) {
    ResizeTap& t = taps[static_cast<size_t>(d)];
    if (mode == ResizeMode::Nearest) {
      const float scale = static_cast<float>(in) / static_cast<float>(out);
      t.i0 = t.i1 = std::min(static_cast<int64_t>(std::floor(static_cast<float>(d) * scale)), in - 1);
    } else if (in == out) {
      t.i0 = t.i1 = d;
    } else {
      const float scale = out > 1 ? static_cast<float>(in - 1) / static_cast<float>(out - 1) : 0.0f;
      const double src = static_cast<double>(scale) * static_cast<double>(d);
      t.i0 = static_cast<int64_t>(src);
      t.i1 = t.i0 + (t.i0 < in - 1 ? 1 : 0);
      t.w1 = static_cast<float>(std::min(std::max(src - static_cast<double>(t.i0), 0.0), 1.0));
      t.w0 = 1.0f - t.w1;
    }
  }
  return taps;
}

}  // namespace cogstereo::ops
