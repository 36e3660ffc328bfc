// Mirrors weights/seeded.py exactly: SplitMix64 over (seed, FNV-1a(key), index), 24-bit
// uniforms, float64 arithmetic rounded once to float32, the same per-key value rules.
#include <cmath>

#include "cogstereo/weights.hpp"
#include "weights/json.hpp"

namespace cogstereo {

namespace {

uint64_t fnv1a64(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

void valueRule(const std::string& name, const std::vector<int64_t>& shape, double& lo, double& hi) {
  const std::string leaf = name.substr(name.rfind('.') + 1);
  int64_t fanIn = 1;
  for (size_t i = 1; i < shape.size(); ++i) fanIn *= shape[i];
  if (leaf == "running_var")
    lo = 0.5, hi = 1.5;
  else if (leaf == "running_mean" || leaf == "bias")
    lo = -0.1, hi = 0.1;
  else if (leaf == "weight" && shape.size() == 1)
    lo = 0.8, hi = 1.2;
  else if (leaf == "gamma")
    lo = 0.05, hi = 0.15;
  else if (leaf == "weight") {
    hi = std::sqrt(3.0 / static_cast<double>(shape.size() > 1 ? fanIn : 1));
    lo = -hi;
  } else
    lo = -0.5, hi = 0.5;
}

}  // namespace

std::vector<float> seededTensor(uint64_t seed, const std::string& name, const std::vector<int64_t>& shape) {
  int64_t count = 1;
  for (int64_t d : shape) count *= d;
  double lo = 0, hi = 0;
  valueRule(name, shape, lo, hi);
  const uint64_t base = fnv1a64(name) ^ (seed * 0x9E3779B97F4A7C15ull);
  std::vector<float> out(static_cast<size_t>(count));
  for (int64_t i = 0; i < count; ++i) {
    const double u = static_cast<double>(splitmix64(base + static_cast<uint64_t>(i)) >> 40) * (1.0 / (1 << 24));
    out[static_cast<size_t>(i)] = static_cast<float>(lo + (hi - lo) * u);
  }
  return out;
}

void writeSeededWeights(const std::string& path, uint64_t seed, const std::vector<ExpectedWeight>& keys,
                        const std::map<std::string, std::string>& metadata) {
  std::vector<NamedTensor> tensors;
  for (const auto& k : keys) tensors.push_back({k.name, k.shape, seededTensor(seed, k.name, k.shape)});
  writeSafetensors(path, tensors, metadata);
}

void writeSeededWeightsOfGolden(const std::string& path, uint64_t seed, const WeightStore& golden,
                                const std::string& family) {
  std::vector<ExpectedWeight> keys;
  for (const auto& e : json::parse(golden.metadataValue("weight_keys")).array) {
    ExpectedWeight k{e.array.at(0).string, {}};
    for (const auto& d : e.array.at(1).array) k.shape.push_back(d.integer);
    keys.push_back(k);
  }
  writeSeededWeights(
      path, seed, keys,
      {{"family", family}, {"model", golden.metadataValue("model")}, {"config", golden.metadataValue("config")}});
}

}  // namespace cogstereo
