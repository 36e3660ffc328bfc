// Fused multi-head attention: shape inference here; the kernel plan follows.
#include "cogstereo/error.hpp"
#include "ops/layout.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

Shape inferAttentionShape(const std::string& node, const Shape& q, const Shape& k, const Shape& v,
                          const AttentionParams& p) {
  auto fail = [&](const std::string& why) { throw Error(ErrorKind::InvalidArgument, node + ": " + why); };
  if (p.heads < 1 || p.dim < 1 || p.dim % p.heads) fail("dim " + std::to_string(p.dim) + " must be a positive multiple of heads " + std::to_string(p.heads));
  if (p.dim % 4 || p.qOffset % 4 || p.kOffset % 4 || p.vOffset % 4 || p.qOffset < 0 || p.kOffset < 0 || p.vOffset < 0)
    fail("dim and channel offsets must be non-negative multiples of 4");
  if (q.h != 1 || k.h != 1 || v.h != 1) fail("q, k, v must be token matrices {B, C, 1, N}");
  if (q.n != k.n || q.n != v.n) fail("q, k, v batch sizes differ: " + q.str() + ", " + k.str() + ", " + v.str());
  if (k.w != v.w) fail("k has " + std::to_string(k.w) + " tokens but v has " + std::to_string(v.w));
  if (p.qOffset + p.dim > q.c || p.kOffset + p.dim > k.c || p.vOffset + p.dim > v.c)
    fail("channels [offset, offset + " + std::to_string(p.dim) + ") exceed q " + q.str() + ", k " + k.str() + " or v " + v.str());
  return {q.n, p.dim, 1, q.w};
}

NodeKernels planAttention(const Graph&, const Graph::Node& node, const PlanOptions&) {
  throw Error(ErrorKind::Unsupported, node.name + ": the attention kernel is not built yet");
}

}  // namespace cogstereo::ops
