// Token moves: prependToken (the token first, pixel (y, x) at token 1 + y * w + x) and
// tokensToImage (the leading tokens dropped, the rest row-major), with channel counts that leave
// padding lanes. Pure copies: equal on every driver, random data included.
#include <string>

#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

const Rule kCopy{.tolerance = {0, 0}};

KernelCase prependCase(Shape image) {
  return {.name = "image " + image.str(),
          .build =
              [=](CaseGraph& cg) {
                cg.output("tokens",
                          cg.graph.prependToken(cg.input("image", image), cg.constant("cls", {1, image.c, 1, 1})));
              },
          .rule = kCopy};
}

KernelCase tokensToImageCase(int skip, int64_t h, int64_t w) {
  const Shape tokens{2, 7, 1, skip + h * w};
  return {
      .name = "skip " + std::to_string(skip) + " of " + tokens.str() + ", onto " + std::to_string(h) + "x" +
              std::to_string(w),
      .build =
          [=](CaseGraph& cg) { cg.output("image", cg.graph.tokensToImage(cg.input("tokens", tokens), skip, h, w)); },
      .rule = kCopy};
}

}  // namespace

std::vector<KernelCase> kernelCasesPrependToken() {
  return {prependCase({1, 6, 3, 5}), prependCase({2, 384, 4, 7}), prependCase({1, 1, 1, 1})};
}

std::vector<KernelCase> kernelCasesTokensToImage() {
  return {tokensToImageCase(0, 4, 6), tokensToImageCase(1, 4, 6), tokensToImageCase(5, 4, 6)};
}

}  // namespace cogstereo::check
