// Kernels and references of the ops being written (layer norm, resize, token moves, attention,
// conv_transpose2d): each moves to its own file as it lands.
#include "cogstereo/error.hpp"
#include "ops/ops.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

NodeKernels planLayerNorm(const Graph&, const Graph::Node& n, const PlanOptions&) {
  throw Error(ErrorKind::Unsupported, n.name + ": not built yet");
}
NodeKernels planResize(const Graph&, const Graph::Node& n, const PlanOptions&) {
  throw Error(ErrorKind::Unsupported, n.name + ": not built yet");
}
NodeKernels planTokens(const Graph&, const Graph::Node& n, const PlanOptions&) {
  throw Error(ErrorKind::Unsupported, n.name + ": not built yet");
}
HostTensor referenceLayerNorm(const HostTensor&, const HostTensor&, const HostTensor&, float) {
  throw Error(ErrorKind::Unsupported, "referenceLayerNorm: not built yet");
}
HostTensor referenceConvTranspose2d(const HostTensor&, const HostTensor&, const HostTensor*, const ConvTranspose2dParams&,
                                    const ActivationSpec&) {
  throw Error(ErrorKind::Unsupported, "referenceConvTranspose2d: not built yet");
}
HostTensor referenceResize(const HostTensor&, int64_t, int64_t, ResizeMode) {
  throw Error(ErrorKind::Unsupported, "referenceResize: not built yet");
}
HostTensor referencePrependToken(const HostTensor&, const HostTensor&) {
  throw Error(ErrorKind::Unsupported, "referencePrependToken: not built yet");
}
HostTensor referenceTokensToImage(const HostTensor&, int, int64_t, int64_t) {
  throw Error(ErrorKind::Unsupported, "referenceTokensToImage: not built yet");
}

}  // namespace cogstereo::ops
