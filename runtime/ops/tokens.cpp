// Token moves: prependToken (image -> tokens, a constant token first) and tokensToImage
// (tokens -> image, leading tokens dropped); one copy kernel (shaders/token_copy.comp).
#include "cogstereo/error.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 128;
constexpr uint32_t kPerInvocation = 8;
}  // namespace

NodeKernels planTokens(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape in = graph.tensors()[node.inputs[0]].shape;
  const Shape out = graph.tensors()[node.output].shape;
  checkIndexRange(node.name, "input", packedTexels(in));
  checkIndexRange(node.name, "output", packedTexels(out));
  const bool prepend = node.op == OpKind::PrependToken;
  const int prefix = prepend ? 1 : 0;
  const int skip = prepend ? 0 : std::get<TokensToImageAttrs>(node.attrs).skip;
  // tokensToImage has no token: the source is bound in its place so the layout stays fixed.
  const int tokenId = prepend ? node.inputs[1] : node.inputs[0];

  const int64_t total = packedTexels(out);
  KernelDispatch d;
  d.pipeline.shader = "token_copy";
  d.pipeline.spec = {kLocalSize, kPerInvocation};
  d.pipeline.bindings = {vk::BindingType::TexelBuffer, vk::BindingType::TexelBuffer, vk::BindingType::StorageBuffer};
  d.bindings = {{KernelBinding::Source::Tensor, node.inputs[0], false},
                {KernelBinding::Source::Tensor, tokenId, false},
                {KernelBinding::Source::Tensor, node.output, true}};
  foldGroups(ceilDiv(total, kLocalSize * kPerInvocation), *options.device, d.groups, node.name);
  d.push = {static_cast<uint32_t>(total), static_cast<uint32_t>(channels4(out)), static_cast<uint32_t>(in.h * in.w),
            static_cast<uint32_t>(out.h * out.w), static_cast<uint32_t>(prefix), static_cast<uint32_t>(skip), d.groups[0]};
  d.pipeline.pushBytes = static_cast<uint32_t>(d.push.size() * 4);

  NodeKernels k;
  k.dispatches.push_back(std::move(d));  // a copy: no FLOPs
  return k;
}

}  // namespace cogstereo::ops
