// References of the ops being written (attention): each moves to its own file as it lands.
#include "cogstereo/error.hpp"
#include "ops/ops.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceAttention(const HostTensor&, const HostTensor&, const HostTensor&, const AttentionParams&) {
  throw Error(ErrorKind::Unsupported, "referenceAttention: not built yet");
}

}  // namespace cogstereo::ops
