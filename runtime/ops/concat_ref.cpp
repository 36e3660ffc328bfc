// Plain C++ reference of concatenation along channels: input k's channel c lands at channel
// (sum of the earlier inputs' channels) + c. Volumes too: the depth rides along.
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceConcat(const std::vector<const HostTensor*>& inputs) {
  Shape s = inputs[0]->shape;
  s.c = 0;
  for (const HostTensor* t : inputs) s.c += t->shape.c;
  HostTensor y(s);
  int64_t offset = 0;
  for (const HostTensor* t : inputs) {
    for (int64_t n = 0; n < s.n; ++n)
      for (int64_t c = 0; c < t->shape.c; ++c)
        for (int64_t z = 0; z < s.d; ++z)
          for (int64_t h = 0; h < s.h; ++h)
            for (int64_t w = 0; w < s.w; ++w) y.at(n, offset + c, z, h, w) = t->at(n, c, z, h, w);
    offset += t->shape.c;
  }
  return y;
}

HostTensor referenceConcatNode(const ReferenceNode& r) {
  std::vector<const HostTensor*> parts;
  for (size_t k = 0; k < r.inputCount(); ++k) parts.push_back(&r.in(k));
  return referenceConcat(parts);
}

}  // namespace cogstereo::ops
