#include "models/weight_reader.hpp"

#include <algorithm>

#include "cogstereo/error.hpp"

namespace cogstereo::models {

void requireModelWeights(const WeightStore& store, const std::vector<ExpectedWeight>& expected,
                         const std::string& model) {
  const std::vector<std::string> unexpected = store.validate(expected);
  if (!unexpected.empty())
    throw Error(ErrorKind::InvalidArgument, "weights '" + store.path() + "' hold " + std::to_string(unexpected.size()) +
                                                " tensors the " + model + " model does not have, e.g. '" +
                                                unexpected[0] + "'");
}

std::vector<float> KeyRecorder::floats(const std::string& name, const std::vector<int64_t>& shape) {
  if (std::none_of(keys_.begin(), keys_.end(), [&](const ExpectedWeight& k) { return k.name == name; }))
    keys_.push_back({name, shape});
  int64_t count = 1;
  for (int64_t d : shape) count *= d;
  return std::vector<float>(static_cast<size_t>(count), 0.0f);
}

}  // namespace cogstereo::models
