// The safetensors WeightStore: round trips, every corruption it must reject with a message
// naming the problem, a fuzz pass that must never crash, and BatchNorm folding.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "cogstereo/weights.hpp"
#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;
namespace fs = std::filesystem;

namespace {

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("cogstereo_w_" + std::to_string(::getpid()) + "_" + name)).string();
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string lengthPrefix(uint64_t n) {
  std::string s(8, '\0');
  for (int i = 0; i < 8; ++i) s[i] = static_cast<char>((n >> (8 * i)) & 0xff);
  return s;
}

// A file with the given header JSON and data bytes.
std::string rawFile(const std::string& header, const std::string& data) {
  return lengthPrefix(header.size()) + header + data;
}

std::string errorOf(const std::string& path) {
  try {
    WeightStore store(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string floatBytes(std::initializer_list<float> v) {
  std::string s;
  for (float f : v) s.append(reinterpret_cast<const char*>(&f), 4);
  return s;
}

}  // namespace

TEST_CASE("safetensors written by us read back with names, shapes, values and metadata") {
  const std::string path = tempPath("roundtrip.safetensors");
  writeSafetensors(path, {{"conv.weight", {2, 1, 1, 3}, {1, 2, 3, 4, 5, 6}}, {"a\"quoted\\name", {2}, {-1.5f, 7}}},
                   {{"model", "igev"}, {"config", "{\"iters\": 32}"}});
  WeightStore store(path);
  CHECK(store.metadataValue("model") == "igev");
  CHECK(store.metadataValue("config") == "{\"iters\": 32}");
  REQUIRE(store.tensors().size() == 2);
  CHECK(store.floats("conv.weight", {2, 1, 1, 3}) == std::vector<float>{1, 2, 3, 4, 5, 6});
  CHECK(store.floats("a\"quoted\\name", {2}) == std::vector<float>{-1.5f, 7});
  CHECK(store.hostTensor("conv.weight", {2, 1, 1, 3}, {2, 1, 1, 3}).at(1, 0, 0, 2) == 6.0f);
  CHECK_THROWS_WITH(store.metadataValue("nope"), doctest::Contains("the metadata has no 'nope' entry"));
  fs::remove(path);
}

TEST_CASE("F16 and BF16 tensors are widened to float32 exactly") {
  const std::string path = tempPath("half.safetensors");
  // F16: 1.0 = 0x3c00, -2.0 = 0xc000, 65504 = 0x7bff, smallest subnormal 2^-24 = 0x0001
  // BF16: 1.0 = 0x3f80, -0.5 = 0xbf00
  const unsigned char f16[] = {0x00, 0x3c, 0x00, 0xc0, 0xff, 0x7b, 0x01, 0x00};
  const unsigned char bf16[] = {0x80, 0x3f, 0x00, 0xbf};
  const std::string data =
      std::string(reinterpret_cast<const char*>(f16), 8) + std::string(reinterpret_cast<const char*>(bf16), 4);
  writeBytes(
      path,
      rawFile(
          R"({"h":{"dtype":"F16","shape":[4],"data_offsets":[0,8]},"b":{"dtype":"BF16","shape":[2],"data_offsets":[8,12]}})",
          data));
  WeightStore store(path);
  CHECK(store.floats("h", {4}) == std::vector<float>{1.0f, -2.0f, 65504.0f, std::ldexp(1.0f, -24)});
  CHECK(store.floats("b", {2}) == std::vector<float>{1.0f, -0.5f});
  fs::remove(path);
}

TEST_CASE("corrupt files are rejected with a message naming the problem") {
  const std::string path = tempPath("corrupt.safetensors");
  const std::string good =
      R"({"a":{"dtype":"F32","shape":[2,3],"data_offsets":[0,24]},"b":{"dtype":"F32","shape":[3],"data_offsets":[24,36]}})";
  const std::string data = floatBytes({0, 1, 2, 3, 4, 5, 6, 7, 8});
  struct Case {
    const char* what;
    std::string bytes;
    const char* message;
  };
  const Case cases[] = {
      {"too short", "abc", "too short for the 8-byte header length"},
      {"header length beyond the file", lengthPrefix(5000) + good, "header length 5000 runs past the end of the file"},
      {"absurd header length", lengthPrefix(1ull << 40) + good, "exceeds the 100 MiB limit"},
      {"truncated data", rawFile(good, data.substr(0, 30)),
       "tensor 'b': data_offsets [24, 36] reach past the data section (30 bytes)"},
      {"offset out of range", rawFile(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[40,48]}})", data),
       "tensor 'a': data_offsets [40, 48] reach past the data section"},
      {"overlapping tensors",
       rawFile(
           R"({"a":{"dtype":"F32","shape":[4],"data_offsets":[0,16]},"b":{"dtype":"F32","shape":[4],"data_offsets":[8,24]}})",
           data),
       "tensors 'a' [0, 16) and 'b' [8, 24) overlap"},
      {"unknown dtype", rawFile(R"({"a":{"dtype":"F33","shape":[2],"data_offsets":[0,8]}})", data),
       "tensor 'a': unknown dtype \"F33\""},
      {"shape and bytes disagree", rawFile(R"({"a":{"dtype":"F32","shape":[2,3],"data_offsets":[0,12]}})", data),
       "tensor 'a': data_offsets hold 12 bytes but shape [2, 3] of F32 needs 24"},
      {"backwards offsets", rawFile(R"({"a":{"dtype":"F32","shape":[0],"data_offsets":[8,0]}})", data),
       "run backwards"},
      {"negative dimension", rawFile(R"({"a":{"dtype":"F32","shape":[-2],"data_offsets":[0,8]}})", data),
       "shape entries must be non-negative integers"},
      {"invalid JSON", rawFile(R"({"a":{"dtype":"F32" "shape":[2]}})", data),
       "the header is not valid JSON: offset 20: expected '}'"},
      {"trailing garbage", rawFile(good + "x", data), "unexpected data after the JSON value"},
      {"duplicate key",
       rawFile(
           R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
           data),
       "duplicate key \"a\""},
      {"not an object", rawFile("[1,2]", data), "the header is not a JSON object"},
      {"missing offsets", rawFile(R"({"a":{"dtype":"F32","shape":[2]}})", data), "tensor 'a': no \"data_offsets\""},
      {"bad metadata", rawFile(R"({"__metadata__":{"k":3}})", data), "__metadata__ entry 'k' is not a string"},
  };
  for (const Case& c : cases) {
    CAPTURE(std::string(c.what));
    writeBytes(path, c.bytes);
    const std::string err = errorOf(path);
    CHECK_MESSAGE(err.find(c.message) != std::string::npos, err);
    CHECK(err.find("weights '" + path + "'") != std::string::npos);
  }
  fs::remove(path);
  CHECK(errorOf(tempPath("does-not-exist")).find("cannot open weights") != std::string::npos);
}

TEST_CASE("validate reports missing keys, wrong shapes and unexpected keys") {
  const std::string path = tempPath("validate.safetensors");
  writeSafetensors(path, {{"a", {2, 3}, std::vector<float>(6)}, {"extra", {1}, {0}}});
  WeightStore store(path);
  CHECK_THROWS_WITH(
      store.validate({{"a", {3, 2}}, {"b", {4}}}),
      doctest::Contains(
          "2 tensors do not match the model:\n  'a' has shape [2, 3], expected [3, 2]\n  missing 'b' [4]"));
  CHECK(store.validate({{"a", {2, 3}}}) == std::vector<std::string>{"extra"});
  CHECK_THROWS_WITH(store.floats("a", {6}), doctest::Contains("tensor 'a' has shape [2, 3], expected [6]"));
  CHECK_THROWS_WITH(store.floats("zzz", {1}), doctest::Contains("missing tensor 'zzz'"));
  fs::remove(path);
  const std::string ints = tempPath("ints.safetensors");
  writeBytes(ints, rawFile(R"({"n":{"dtype":"I64","shape":[],"data_offsets":[0,8]}})", std::string(8, '\0')));
  CHECK_THROWS_WITH(WeightStore(ints).floats("n", {}), doctest::Contains("tensor 'n' is I64, expected a float type"));
  fs::remove(ints);
}

TEST_CASE("random bytes and mutated headers never crash the loader") {
  const std::string path = tempPath("fuzz.safetensors");
  const std::string header =
      R"({"__metadata__":{"m":"x"},"a":{"dtype":"F32","shape":[2,3],"data_offsets":[0,24]},"b":{"dtype":"F16","shape":[3],"data_offsets":[24,30]}})";
  const std::string valid = rawFile(header, floatBytes({0, 1, 2, 3, 4, 5, 6, 7}).substr(0, 30));
  std::mt19937 rng(12345);
  int accepted = 0, rejected = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    std::string bytes;
    switch (iter % 4) {
      case 0: {  // pure noise
        bytes.resize(rng() % 200);
        for (char& c : bytes) c = static_cast<char>(rng());
        break;
      }
      case 1: {  // a few bytes flipped anywhere
        bytes = valid;
        for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k)
          bytes[rng() % bytes.size()] = static_cast<char>(rng());
        break;
      }
      case 2:  // truncated anywhere
        bytes = valid.substr(0, rng() % valid.size());
        break;
      default: {  // header digits rewritten: offsets and shapes point anywhere
        bytes = valid;
        for (size_t i = 8; i < 8 + header.size(); ++i)
          if (bytes[i] >= '0' && bytes[i] <= '9' && rng() % 3 == 0) bytes[i] = static_cast<char>('0' + rng() % 10);
        break;
      }
    }
    writeBytes(path, bytes);
    try {
      WeightStore store(path);
      for (const WeightInfo& w : store.tensors())
        if (w.dtype == WeightDType::F32 || w.dtype == WeightDType::F16) (void)store.floats(w.name, w.shape);
      ++accepted;
    } catch (const Error&) {
      ++rejected;
    }
  }
  CHECK(accepted > 0);
  CHECK(rejected > 0);
  fs::remove(path);
}

TEST_CASE("BatchNorm folded into its conv gives the conv-then-BN result") {
  const std::string path = tempPath("bn.safetensors");
  const HostTensor w = randomTensor({6, 4, 3, 3}, 1), b = randomTensor({1, 6, 1, 1}, 2);
  const HostTensor gamma = randomTensor({1, 6, 1, 1}, 3, 0.5f, 2.0f), beta = randomTensor({1, 6, 1, 1}, 4);
  const HostTensor mean = randomTensor({1, 6, 1, 1}, 5), var = randomTensor({1, 6, 1, 1}, 6, 0.1f, 3.0f);
  writeSafetensors(path, {{"conv.weight", {6, 4, 3, 3}, w.data},
                          {"conv.bias", {6}, b.data},
                          {"bn.weight", {6}, gamma.data},
                          {"bn.bias", {6}, beta.data},
                          {"bn.running_mean", {6}, mean.data},
                          {"bn.running_var", {6}, var.data}});
  WeightStore store(path);
  const FoldedConv folded = foldBatchNorm(store, "conv", "bn", {6, 4, 3, 3});
  const HostTensor x = randomTensor({1, 4, 7, 8}, 7);
  const Conv2dParams p{.padH = 1, .padW = 1};
  const HostTensor y = cogstereo::ops::referenceConv2d(x, folded.weight, &folded.bias, p, {});
  HostTensor expected = cogstereo::ops::referenceConv2d(x, w, &b, p, {});
  for (int64_t c = 0; c < 6; ++c)
    for (int64_t i = 0; i < 7 * 8; ++i) {
      float& v = expected.data[static_cast<size_t>(c * 56 + i)];
      v = static_cast<float>((v - mean.data[c]) / std::sqrt(double(var.data[c]) + 1e-5) * gamma.data[c] + beta.data[c]);
    }
  const Comparison cmp = compare(y, expected, {1e-5, 1e-5});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
  fs::remove(path);
}

TEST_CASE("BatchNorm folds into transposed and 3-D convs along their output-channel axis") {
  const std::string path = tempPath("bn_t.safetensors");
  const HostTensor w2 = randomTensor({3, 5, 4, 4}, 1),
                   w3 = randomTensor({5, 3, 2, 3, 3}, 2);  // [Cin, Cout, ..] / [O, I, D, H, W]
  const HostTensor gamma = randomTensor({1, 5, 1, 1}, 3, 0.5f, 2.0f), beta = randomTensor({1, 5, 1, 1}, 4);
  const HostTensor mean = randomTensor({1, 5, 1, 1}, 5), var = randomTensor({1, 5, 1, 1}, 6, 0.1f, 3.0f);
  writeSafetensors(path, {{"t.weight", {3, 5, 4, 4}, w2.data},
                          {"v.weight", {5, 3, 2, 3, 3}, w3.data},
                          {"bn.weight", {5}, gamma.data},
                          {"bn.bias", {5}, beta.data},
                          {"bn.running_mean", {5}, mean.data},
                          {"bn.running_var", {5}, var.data}});
  WeightStore store(path);
  auto alpha = [&](int64_t o) { return gamma.data[o] / std::sqrt(var.data[o] + 1e-5f); };
  const FoldedConv t = foldBatchNormTransposed(store, "t", "bn", {3, 5, 4, 4});
  CHECK(t.weight.shape == Shape{3, 5, 4, 4});
  for (int64_t i = 0; i < 3; ++i)
    for (int64_t o = 0; o < 5; ++o)
      for (int64_t k = 0; k < 16; ++k)
        CHECK(t.weight.data[(i * 5 + o) * 16 + k] == w2.data[(i * 5 + o) * 16 + k] * alpha(o));
  const FoldedConv v = foldBatchNorm(store, "v", "bn", {5, 3, 2, 3, 3});
  Shape vs{5, 3, 3, 3};
  vs.d = 2;
  CHECK(v.weight.shape == vs);
  for (int64_t o = 0; o < 5; ++o) {
    CHECK(v.bias.data[o] == beta.data[o] - mean.data[o] * alpha(o));
    for (int64_t k = 0; k < 54; ++k) CHECK(v.weight.data[o * 54 + k] == w3.data[o * 54 + k] * alpha(o));
  }
  fs::remove(path);
}
