// ConvTranspose2d: shape inference here; the kernel plan follows.
#include "cogstereo/error.hpp"
#include "ops/layout.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

Shape inferConvTranspose2dShape(const std::string& node, const Shape& x, const Shape& w, const Shape* bias,
                                const ConvTranspose2dParams& p) {
  auto fail = [&](const std::string& why) { throw Error(ErrorKind::InvalidArgument, node + ": " + why); };
  if (p.strideH < 1 || p.strideW < 1) fail("stride must be >= 1");
  if (p.padH < 0 || p.padW < 0 || p.outputPadH < 0 || p.outputPadW < 0) fail("padding must be >= 0");
  if (p.outputPadH >= p.strideH || p.outputPadW >= p.strideW) fail("output padding must be smaller than the stride");
  if (w.n != x.c)
    fail("weight " + w.str() + " expects " + std::to_string(w.n) + " input channels, input " + x.str() + " has " +
         std::to_string(x.c));
  if (bias && !(*bias == Shape{1, w.c, 1, 1})) fail("bias " + bias->str() + ", expected 1x" + std::to_string(w.c) + "x1x1");
  const int64_t oh = (x.h - 1) * p.strideH - 2 * p.padH + w.h + p.outputPadH;
  const int64_t ow = (x.w - 1) * p.strideW - 2 * p.padW + w.w + p.outputPadW;
  if (oh < 1 || ow < 1) fail("the output would be " + std::to_string(oh) + "x" + std::to_string(ow));
  return {x.n, w.c, oh, ow};
}

NodeKernels planConvTranspose2d(const Graph&, const Graph::Node& node, const PlanOptions&) {
  throw Error(ErrorKind::Unsupported, node.name + ": the conv_transpose2d kernel is not built yet");
}

}  // namespace cogstereo::ops
