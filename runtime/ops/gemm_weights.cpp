#include "ops/gemm_weights.hpp"

#include <algorithm>

#include "ops/layout.hpp"

namespace cogstereo::ops {

std::vector<float> packGemmWeights(const HostTensor& w, bool transposed, int64_t cin4, int64_t cout4) {
  const int64_t taps = w.shape.d * w.shape.h * w.shape.w;
  std::vector<float> out(static_cast<size_t>(taps * cin4 * 4 * cout4 * 4), 0.0f);
  for (int64_t a = 0; a < w.shape.n; ++a)
    for (int64_t b = 0; b < w.shape.c; ++b) {
      const int64_t co = transposed ? b : a, ci = transposed ? a : b;
      for (int64_t t = 0; t < taps; ++t)
        out[static_cast<size_t>(((t * cin4 * 4 + ci) * cout4) * 4 + co)] =
            w.data[static_cast<size_t>((a * w.shape.c + b) * taps + t)];
    }
  return out;
}

std::vector<float> packBias(const HostTensor* bias, int64_t cout) {
  std::vector<float> out(static_cast<size_t>(ceilDiv(cout, 4) * 4), 0.0f);
  if (bias) std::copy(bias->data.begin(), bias->data.end(), out.begin());
  return out;
}

}  // namespace cogstereo::ops
