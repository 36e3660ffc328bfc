// Reference of depthToChannels: NCDHW order with C = 1 is already N, D, H, W order.
#include "cogstereo/error.hpp"
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceDepthToChannels(const HostTensor& volume) {
  const Shape& s = volume.shape;
  if (s.c != 1)
    throw Error(ErrorKind::InvalidArgument, "depthToChannels: volume " + s.str() + " must have one channel");
  return HostTensor(Shape{s.n, s.d, s.h, s.w}, volume.data);
}

HostTensor referenceReshapeNode(const ReferenceNode& r) {
  return HostTensor(r.outShape(), r.in(0).data);  // NCDHW order is kept
}

HostTensor referenceDepthToChannelsNode(const ReferenceNode& r) { return referenceDepthToChannels(r.in(0)); }

}  // namespace cogstereo::ops
