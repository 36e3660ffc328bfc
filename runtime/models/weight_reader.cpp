#include "models/weight_reader.hpp"

#include <algorithm>

namespace cogstereo::models {

std::vector<float> KeyRecorder::floats(const std::string& name, const std::vector<int64_t>& shape) {
  if (std::none_of(keys_.begin(), keys_.end(), [&](const ExpectedWeight& k) { return k.name == name; }))
    keys_.push_back({name, shape});
  int64_t count = 1;
  for (int64_t d : shape) count *= d;
  return std::vector<float>(static_cast<size_t>(count), 0.0f);
}

}  // namespace cogstereo::models
