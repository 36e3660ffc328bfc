#pragma once
// The C++ twin of weights/seeded.py: the same deterministic test weights, bit for bit, from
// a seed and a key list, so golden files need not carry the weights.
#include <cstdint>
#include <string>
#include <vector>

#include "cogstereo/weights.hpp"

namespace testutil {

std::vector<float> seededTensor(uint64_t seed, const std::string& name, const std::vector<int64_t>& shape);

// Writes every listed tensor, seeded, as a safetensors file the model builders can load.
void writeSeededWeights(const std::string& path, uint64_t seed, const std::vector<cogstereo::ExpectedWeight>& keys,
                        const std::map<std::string, std::string>& metadata);

}  // namespace testutil
