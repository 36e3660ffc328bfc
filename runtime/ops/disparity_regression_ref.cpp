// Plain C++ reference of IGEV's initial disparity: softmax over the depth of a one-channel
// volume, then the expectation of the bin index, in the kernel's order (max, sum of
// exponentials, then the weighted sum with each probability divided out first).
#include <algorithm>
#include <cmath>

#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceDisparityRegression(const HostTensor& logits) {
  const Shape& s = logits.shape;
  HostTensor out({s.n, 1, s.h, s.w});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t y = 0; y < s.h; ++y)
      for (int64_t x = 0; x < s.w; ++x) {
        float m = logits.at(n, 0, 0, y, x);
        for (int64_t z = 1; z < s.d; ++z) m = std::max(m, logits.at(n, 0, z, y, x));
        float sum = 0.0f;
        for (int64_t z = 0; z < s.d; ++z) sum += std::exp(logits.at(n, 0, z, y, x) - m);
        float disparity = 0.0f;
        for (int64_t z = 0; z < s.d; ++z)
          disparity += std::exp(logits.at(n, 0, z, y, x) - m) / sum * static_cast<float>(z);
        out.at(n, 0, y, x) = disparity;
      }
  return out;
}

HostTensor referenceDisparityRegressionNode(const ReferenceNode& r) { return referenceDisparityRegression(r.in(0)); }

}  // namespace cogstereo::ops
