// Eval-mode BatchNorm folded into the convolution before it, at load: one kernel instead of
// two passes over the activation. Changes rounding at the 1e-7 relative level only.
#include <cmath>

#include "cogstereo/weights.hpp"

namespace cogstereo {

namespace {

FoldedConv fold(const WeightStore& store, const std::string& conv, const std::string& bn,
                const std::vector<int64_t>& weightShape, float eps, int outAxis) {
  const std::vector<int64_t> vec{weightShape.at(outAxis)};
  BatchNormValues v{store.floats(bn + ".weight", vec), store.floats(bn + ".bias", vec),
                    store.floats(bn + ".running_mean", vec), store.floats(bn + ".running_var", vec)};
  std::vector<float> bias;
  if (store.find(conv + ".bias")) bias = store.floats(conv + ".bias", vec);
  return foldBatchNormValues(store.floats(conv + ".weight", weightShape), weightShape, std::move(bias), v, eps,
                             outAxis);
}

}  // namespace

Shape weightTensorShape(const std::vector<int64_t>& s) {
  Shape ws{s.at(0), 1, 1, 1};
  if (s.size() > 1) ws.c = s[1];
  if (s.size() == 5) {
    ws.d = s[2];
    ws.h = s[3];
    ws.w = s[4];
  } else {
    if (s.size() > 2) ws.h = s[2];
    if (s.size() > 3) ws.w = s[3];
  }
  return ws;
}

FoldedConv foldBatchNormValues(std::vector<float> w, const std::vector<int64_t>& weightShape, std::vector<float> b,
                               const BatchNormValues& bn, float eps, int outAxis) {
  const int64_t cout = weightShape.at(outAxis);
  if (b.empty()) b.assign(static_cast<size_t>(cout), 0.0f);
  const size_t outer = outAxis == 0 ? 1 : static_cast<size_t>(weightShape[0]);
  const size_t inner = w.size() / (outer * static_cast<size_t>(cout));  // elements per (outer, out channel)
  std::vector<float> bias(static_cast<size_t>(cout));
  for (size_t o = 0; o < static_cast<size_t>(cout); ++o) {
    // alpha and shift as PyTorch's CPU kernel forms them (docs/models.md §3.2)
    const float alpha = bn.gamma[o] / std::sqrt(bn.var[o] + eps);
    const float shift = bn.beta[o] - bn.mean[o] * alpha;
    for (size_t a = 0; a < outer; ++a)
      for (size_t i = 0; i < inner; ++i) w[(a * static_cast<size_t>(cout) + o) * inner + i] *= alpha;
    bias[o] = b[o] * alpha + shift;
  }
  return {HostTensor(weightTensorShape(weightShape), std::move(w)), HostTensor(Shape{1, cout, 1, 1}, std::move(bias))};
}

FoldedConv foldBatchNorm(const WeightStore& store, const std::string& conv, const std::string& bn,
                         const std::vector<int64_t>& weightShape, float eps) {
  return fold(store, conv, bn, weightShape, eps, 0);
}

FoldedConv foldBatchNormTransposed(const WeightStore& store, const std::string& conv, const std::string& bn,
                                   const std::vector<int64_t>& weightShape, float eps) {
  return fold(store, conv, bn, weightShape, eps, 1);
}

}  // namespace cogstereo
