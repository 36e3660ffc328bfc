// Plain C++ references of the token moves: image pixel (y, x) is token 1 + y * w + x after
// prependToken, and token skip + y * w + x becomes pixel (y, x) in tokensToImage.
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referencePrependToken(const HostTensor& image, const HostTensor& token) {
  const Shape& s = image.shape;
  HostTensor t(Shape{s.n, s.c, 1, 1 + s.h * s.w});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c) {
      t.at(n, c, 0, 0) = token.data[static_cast<size_t>(c)];
      for (int64_t y = 0; y < s.h; ++y)
        for (int64_t x = 0; x < s.w; ++x) t.at(n, c, 0, 1 + y * s.w + x) = image.at(n, c, y, x);
    }
  return t;
}

HostTensor referenceTokensToImage(const HostTensor& tokens, int skip, int64_t h, int64_t w) {
  const Shape& s = tokens.shape;
  HostTensor image(Shape{s.n, s.c, h, w});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c)
      for (int64_t y = 0; y < h; ++y)
        for (int64_t x = 0; x < w; ++x) image.at(n, c, y, x) = tokens.at(n, c, 0, skip + y * w + x);
  return image;
}

HostTensor referencePrependTokenNode(const ReferenceNode& r) { return referencePrependToken(r.in(0), r.in(1)); }

HostTensor referenceTokensToImageNode(const ReferenceNode& r) {
  return referenceTokensToImage(r.in(0), r.attrs<TokensToImageAttrs>().skip, r.outShape().h, r.outShape().w);
}

}  // namespace cogstereo::ops
