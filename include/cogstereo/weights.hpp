#pragma once
// Weights in safetensors files: memory-mapped, validated in full before any use, with every
// failure an Error that names the file and the key. BatchNorm is folded into the preceding
// convolution at load.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cogstereo/tensor.hpp"

namespace cogstereo {

enum class WeightDType { F64, F32, F16, BF16, I64, I32, I16, I8, U8, Bool };
const char* weightDTypeName(WeightDType t);
int weightDTypeBytes(WeightDType t);

struct WeightInfo {
  std::string name;
  WeightDType dtype = WeightDType::F32;
  std::vector<int64_t> shape;
  uint64_t begin = 0, end = 0;  // byte range in the data section
  int64_t numel() const;
};

struct ExpectedWeight {
  std::string name;
  std::vector<int64_t> shape;
};

std::string shapeString(const std::vector<int64_t>& shape);  // "[64, 3, 7, 7]"

class WeightStore {
 public:
  explicit WeightStore(const std::string& path);
  ~WeightStore();
  WeightStore(WeightStore&&) noexcept;
  WeightStore& operator=(WeightStore&&) noexcept;

  const std::string& path() const;
  const std::map<std::string, std::string>& metadata() const;
  // The metadata entry, or an error naming the key and the file.
  const std::string& metadataValue(const std::string& key) const;
  const std::vector<WeightInfo>& tensors() const;  // sorted by name
  const WeightInfo* find(const std::string& name) const;

  // The tensor as float32 (stored as F32, F16 or BF16); its shape must equal `shape`.
  std::vector<float> floats(const std::string& name, const std::vector<int64_t>& shape) const;
  // The same, as a HostTensor of the given 4-D shape (same element count, same order).
  HostTensor hostTensor(const std::string& name, const std::vector<int64_t>& shape, Shape as) const;

  // Checks every expected key is present with its shape; reports all problems in one error.
  // Returns the keys present in the file but not expected (callers decide if that is fatal).
  std::vector<std::string> validate(const std::vector<ExpectedWeight>& expected) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// A PyTorch weight shape as a HostTensor shape: [O, I, KH, KW] -> {O, I, KH, KW}; a 3-D conv's
// [O, I, KD, KH, KW] -> {O, I, KH, KW} with depth KD (the same memory order); [C] -> {C, 1, 1, 1}.
Shape weightTensorShape(const std::vector<int64_t>& pytorchShape);

// conv followed by eval-mode BatchNorm, as one conv: y = (conv(x) + b) * a + beta with
// a = gamma / sqrt(var + eps), beta = shift - mean * a. Weight {Cout, Cin/g, KH, KW}.
struct FoldedConv {
  HostTensor weight;
  HostTensor bias;  // {1, Cout, 1, 1}
};
FoldedConv foldBatchNorm(const WeightStore& store, const std::string& conv, const std::string& bn,
                         const std::vector<int64_t>& weightShape, float eps = 1e-5f);
// The fold itself, from values: bias may be empty (a conv without bias); outAxis is the
// weight axis of the output channels (0 for a conv, 1 for a transposed conv).
struct BatchNormValues {
  std::vector<float> gamma, beta, mean, var;
};
FoldedConv foldBatchNormValues(std::vector<float> weight, const std::vector<int64_t>& weightShape,
                               std::vector<float> bias, const BatchNormValues& bn, float eps, int outAxis);
// The same for a transposed conv, whose weight is {Cin, Cout, ...}: BatchNorm scales axis 1.
// Either takes 2-D weights [O, I, KH, KW] or 3-D ones [O, I, KD, KH, KW] (a HostTensor with depth KD).
FoldedConv foldBatchNormTransposed(const WeightStore& store, const std::string& conv, const std::string& bn,
                                   const std::vector<int64_t>& weightShape, float eps = 1e-5f);

// Writes float32 tensors as a safetensors file (for tests, goldens and debugging dumps).
struct NamedTensor {
  std::string name;
  std::vector<int64_t> shape;
  std::vector<float> data;
};
void writeSafetensors(const std::string& path, const std::vector<NamedTensor>& tensors,
                      const std::map<std::string, std::string>& metadata = {});

// Deterministic weights for tests and benchmarks, bit for bit those of weights/seeded.py:
// SplitMix64 over (seed, FNV-1a of the key, index), scaled by a rule chosen from the key.
std::vector<float> seededTensor(uint64_t seed, const std::string& name, const std::vector<int64_t>& shape);
void writeSeededWeights(const std::string& path, uint64_t seed, const std::vector<ExpectedWeight>& keys,
                        const std::map<std::string, std::string>& metadata);
// Seeded weights for the model a golden file (weights/make_goldens.py) was made from: the keys
// and shapes of its "weight_keys" metadata, its "model" and "config", and the given family
// ("dav2", "igev", "cogstereo").
void writeSeededWeightsOfGolden(const std::string& path, uint64_t seed, const WeightStore& golden,
                                const std::string& family);

}  // namespace cogstereo
