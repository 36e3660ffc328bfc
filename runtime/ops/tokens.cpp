// Token moves: prependToken (image -> tokens, a constant token first) and tokensToImage
// (tokens -> image, leading tokens dropped); one copy kernel (shaders/token_copy.comp).
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
NodeKernels planTokens(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape in = graph.tensors()[node.inputs[0]].shape;
  const Shape out = graph.tensors()[node.output].shape;
  const bool prepend = node.op == OpKind::PrependToken;
  const int prefix = prepend ? 1 : 0;
  const int skip = prepend ? 0 : std::get<TokensToImageAttrs>(node.attrs).skip;
  // tokensToImage has no token: the source is bound in its place so the layout stays fixed.
  const int tokenId = prepend ? node.inputs[1] : node.inputs[0];

  const int64_t total = packedTexels(out);

  NodeKernels k;
  k.dispatches.push_back(DispatchBuilder(vk::Shader::token_copy, node.name)
                             .push({{"c4", channels4(out)},
                                    {"inPlane", in.h * in.w},
                                    {"outPlane", out.h * out.w},
                                    {"prefix", prefix},
                                    {"skip", skip}})
                             .read(tensor(node.inputs[0]))
                             .read(tensor(tokenId))
                             .write(tensor(node.output))
                             .texelBlocks(total, *options.device)
                             .build());  // a copy: no FLOPs
  return k;
}
}  // namespace

COGSTEREO_PLAN_WITH(PrependToken, planTokens)
COGSTEREO_PLAN_WITH(TokensToImage, planTokens)

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::prependToken(TensorRef image, TensorRef token, const std::string& name) {
  const std::string n = nodeName(name, "prepend_token");
  const Shape xs = checked(image, n).shape;
  const TensorInfo& ti = checked(token, n);
  if (!(ti.shape == Shape{1, xs.c, 1, 1}))
    throw Error(ErrorKind::InvalidArgument,
                n + ": token " + ti.shape.str() + ", expected 1x" + std::to_string(xs.c) + "x1x1");
  return addNode(n, {image.id, token.id}, PrependTokenAttrs{}, Shape{xs.n, xs.c, 1, 1 + xs.h * xs.w});
}

TensorRef Graph::tokensToImage(TensorRef tokens, int skip, int64_t h, int64_t w, const std::string& name) {
  const std::string n = nodeName(name, "tokens_to_image");
  const Shape ts = checked(tokens, n).shape;
  if (ts.h != 1 || skip < 0 || h < 1 || w < 1 || ts.w != skip + h * w)
    throw Error(ErrorKind::InvalidArgument, n + ": tokens " + ts.str() + " do not hold " + std::to_string(skip) +
                                                " + " + std::to_string(h) + "x" + std::to_string(w) + " tokens");
  return addNode(n, {tokens.id}, TokensToImageAttrs{skip}, Shape{ts.n, ts.c, h, w});
}

}  // namespace cogstereo
