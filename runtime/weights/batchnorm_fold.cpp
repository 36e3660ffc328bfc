// Eval-mode BatchNorm folded into the convolution before it, at load: one kernel instead of
// two passes over the activation. Changes rounding at the 1e-7 relative level only.
#include <cmath>

#include "cogstereo/weights.hpp"

namespace cogstereo {

FoldedConv foldBatchNorm(const WeightStore& store, const std::string& conv, const std::string& bn,
                         const std::vector<int64_t>& weightShape, float eps) {
  const int64_t cout = weightShape.at(0);
  const std::vector<int64_t> vec{cout};
  std::vector<float> w = store.floats(conv + ".weight", weightShape);
  std::vector<float> b(static_cast<size_t>(cout), 0.0f);
  if (store.find(conv + ".bias")) b = store.floats(conv + ".bias", vec);
  const std::vector<float> gamma = store.floats(bn + ".weight", vec), beta = store.floats(bn + ".bias", vec);
  const std::vector<float> mean = store.floats(bn + ".running_mean", vec), var = store.floats(bn + ".running_var", vec);
  const size_t perOut = w.size() / static_cast<size_t>(cout);
  std::vector<float> bias(static_cast<size_t>(cout));
  for (size_t o = 0; o < static_cast<size_t>(cout); ++o) {
    // alpha and shift as PyTorch's CPU kernel forms them (../shared/spec/models.md §3.2)
    const float alpha = gamma[o] / std::sqrt(var[o] + eps);
    const float shift = beta[o] - mean[o] * alpha;
    for (size_t i = 0; i < perOut; ++i) w[o * perOut + i] *= alpha;
    bias[o] = b[o] * alpha + shift;
  }
  Shape ws{weightShape[0], 1, 1, 1};
  if (weightShape.size() > 1) ws.c = weightShape[1];
  if (weightShape.size() > 2) ws.h = weightShape[2];
  if (weightShape.size() > 3) ws.w = weightShape[3];
  return {HostTensor(ws, std::move(w)), HostTensor(Shape{1, cout, 1, 1}, std::move(bias))};
}

}  // namespace cogstereo
