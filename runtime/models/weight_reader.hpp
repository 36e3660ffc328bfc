#pragma once
// Where a model builder gets its weights: a converted file, or a recorder that only notes
// which keys (and shapes) the builder asks for, so a model's key list is derived from the
// builder itself instead of being written out twice.
#include <cstdint>
#include <string>
#include <vector>

#include "cogstereo/weights.hpp"

namespace cogstereo::models {

// An Error unless the file holds exactly the tensors `model` reads (WeightStore::validate).
void requireModelWeights(const WeightStore& store, const std::vector<ExpectedWeight>& expected,
                         const std::string& model);

class WeightReader {
 public:
  virtual ~WeightReader() = default;
  // The tensor's values; its stored shape must equal `shape`.
  virtual std::vector<float> floats(const std::string& name, const std::vector<int64_t>& shape) = 0;
};

class StoreReader : public WeightReader {
 public:
  explicit StoreReader(const WeightStore& store) : store_(store) {}
  std::vector<float> floats(const std::string& name, const std::vector<int64_t>& shape) override {
    return store_.floats(name, shape);
  }

 private:
  const WeightStore& store_;
};

// Another reader's tensors under a key prefix (CogStereo's files hold IGEV as "igev.").
class PrefixReader : public WeightReader {
 public:
  PrefixReader(WeightReader& inner, std::string prefix) : inner_(inner), prefix_(std::move(prefix)) {}
  std::vector<float> floats(const std::string& name, const std::vector<int64_t>& shape) override {
    return inner_.floats(prefix_ + name, shape);
  }

 private:
  WeightReader& inner_;
  std::string prefix_;
};

// Answers zeros and records every request in order (a key asked twice is listed once).
class KeyRecorder : public WeightReader {
 public:
  std::vector<float> floats(const std::string& name, const std::vector<int64_t>& shape) override;
  const std::vector<ExpectedWeight>& keys() const { return keys_; }

 private:
  std::vector<ExpectedWeight> keys_;
};

}  // namespace cogstereo::models
