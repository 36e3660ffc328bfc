// Kernels and references of the ops being written (token moves, attention): each moves to its own
// file as it lands.
#include "cogstereo/error.hpp"
#include "ops/ops.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

NodeKernels planTokens(const Graph&, const Graph::Node& n, const PlanOptions&) {
  throw Error(ErrorKind::Unsupported, n.name + ": not built yet");
}
HostTensor referenceAttention(const HostTensor&, const HostTensor&, const HostTensor&, const AttentionParams&) {
  throw Error(ErrorKind::Unsupported, "referenceAttention: not built yet");
}
HostTensor referencePrependToken(const HostTensor&, const HostTensor&) {
  throw Error(ErrorKind::Unsupported, "referencePrependToken: not built yet");
}
HostTensor referenceTokensToImage(const HostTensor&, int, int64_t, int64_t) {
  throw Error(ErrorKind::Unsupported, "referenceTokensToImage: not built yet");
}

}  // namespace cogstereo::ops
