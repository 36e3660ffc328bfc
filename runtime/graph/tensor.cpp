#include "cogstereo/error.hpp"
#include "cogstereo/tensor.hpp"

namespace cogstereo {

std::string Shape::str() const {
  const std::string depth = d == 1 ? "" : std::to_string(d) + "x";
  return std::to_string(n) + "x" + std::to_string(c) + "x" + depth + std::to_string(h) + "x" + std::to_string(w);
}

HostTensor::HostTensor(Shape s, float fill) : shape(s), data(static_cast<size_t>(s.numel()), fill) {}

HostTensor::HostTensor(Shape s, std::vector<float> values) : shape(s), data(std::move(values)) {
  if (static_cast<int64_t>(data.size()) != s.numel())
    throw Error(ErrorKind::InvalidArgument, "tensor of shape " + s.str() + " needs " + std::to_string(s.numel()) +
                                                " values, got " + std::to_string(data.size()));
}

}  // namespace cogstereo
