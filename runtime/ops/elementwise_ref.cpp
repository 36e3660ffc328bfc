// Plain C++ references of the activations and binary ops.
#include <algorithm>
#include <cmath>

#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

float referenceActivate(float x, const ActivationSpec& act) {
  switch (act.kind) {
    case Activation::None:
      return x;
    case Activation::ReLU:
      return std::max(x, 0.0f);
    case Activation::ReLU6:
      return std::min(std::max(x, 0.0f), 6.0f);
    case Activation::LeakyReLU:
      return x < 0.0f ? x * act.alpha : x;
    case Activation::Sigmoid:
      return static_cast<float>(1.0 / (1.0 + std::exp(-static_cast<double>(x))));
    case Activation::Tanh:
      return static_cast<float>(std::tanh(static_cast<double>(x)));
    case Activation::GELU:
      return static_cast<float>(0.5 * x * (1.0 + std::erf(static_cast<double>(x) / std::sqrt(2.0))));
  }
  return x;
}

HostTensor referenceActivation(const HostTensor& x, const ActivationSpec& act) {
  HostTensor y(x.shape);
  for (size_t i = 0; i < x.data.size(); ++i) y.data[i] = referenceActivate(x.data[i], act);
  return y;
}

HostTensor referenceBinary(BinaryOp op, const HostTensor& a, const HostTensor& b) {
  HostTensor y(a.shape);
  const Shape& s = a.shape;
  const Shape& t = b.shape;
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c)
      for (int64_t z = 0; z < s.d; ++z)
        for (int64_t h = 0; h < s.h; ++h)
          for (int64_t w = 0; w < s.w; ++w) {
            const float av = a.at(n, c, z, h, w);
            const float bv =
                b.at(t.n == 1 ? 0 : n, t.c == 1 ? 0 : c, t.d == 1 ? 0 : z, t.h == 1 ? 0 : h, t.w == 1 ? 0 : w);
            y.at(n, c, z, h, w) = op == BinaryOp::Add ? av + bv : av * bv;
          }
  return y;
}

HostTensor referenceActivationNode(const ReferenceNode& r) {
  return referenceActivation(r.in(0), r.attrs<ActivationAttrs>().act);
}

HostTensor referenceBinaryNode(const ReferenceNode& r) {
  return referenceBinary(r.attrs<BinaryAttrs>().op, r.in(0), r.in(1));
}

}  // namespace cogstereo::ops
