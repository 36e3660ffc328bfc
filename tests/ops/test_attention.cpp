// Fused attention: its kernel cases (ops/attention_cases.cpp: self- and cross-attention, fused
// QKV, batches, one key or query, large scores), the GPU query block a device profile plans,
// identical bits on every run, and the builder's and compiler's checks.
#include <doctest/doctest.h>

#include "test_util.hpp"
#include "vk/device_profile.hpp"

using namespace testutil;

TEST_CASE("attention matches the reference on its kernel cases") { checkKernelCases(OpKind::Attention); }

TEST_CASE("under a device profile attention plans the GPU query block: 64 lanes, one query each, K/V tiles shared") {
  const auto plan = [](DeviceProfile profile, int dim, int heads, std::optional<bool> shared = std::nullopt) {
    Graph g;
    auto x = g.input("qkv", {1, 3 * dim, 1, 97});
    g.attention(x, x, x, {.heads = heads, .dim = dim, .kOffset = dim, .vOffset = 2 * dim});
    const DeviceInfo dev = cogstereo::vk::profiledDevice(context().device(), profile);
    const auto k = cogstereo::ops::planNode(g, 0, {&dev, shared.value_or(dev.preferSharedMemory())});
    const auto& d = k.dispatches.at(0);
    return std::vector<uint32_t>{specValue(d, "local_size_x"), specValue(d, "TQ"), specValue(d, "USE_SHARED"),
                                 specValue(d, "KT")};
  };
  CHECK(plan(DeviceProfile::None, 384, 6) == std::vector<uint32_t>{8, 16, 0, 32});  // lavapipe's 8 SIMD lanes
  CHECK(plan(DeviceProfile::Mobile, 384, 6) == std::vector<uint32_t>{64, 1, 1, 32});
  CHECK(plan(DeviceProfile::Mobile, 384, 6, false) == std::vector<uint32_t>{64, 2, 0, 32});
  // Head dim 128: two 16-key tiles of 128 x 4 bytes each fill the profile's 16 KiB.
  CHECK(plan(DeviceProfile::Mobile, 128, 1)[3] == 16);
}

TEST_CASE("attention gives the same bits with its keys and values staged in shared memory") {
  // The same blocks of keys in the same order: only where k and v are read from changes.
  const HostTensor qkv = randomTensor({2, 384, 1, 75}, 9);
  Graph g;
  auto x = g.input("qkv", qkv.shape);
  g.output("y", g.attention(x, x, x, {.heads = 1, .dim = 128, .kOffset = 128, .vOffset = 256}));
  CompileOptions direct = poisoned(), shared = poisoned();
  direct.useSharedMemory = false;
  shared.useSharedMemory = true;
  CHECK(sameBits(Executor(context(), g, shared).run({{"qkv", qkv}}).at("y"),
                 Executor(context(), g, direct).run({{"qkv", qkv}}).at("y")));
}

TEST_CASE("attention gives identical bits on every run") {
  // Each output is summed in key order inside one invocation: no atomics, no races.
  const AttentionParams p{.heads = 6, .dim = 384, .kOffset = 384, .vOffset = 768};
  const HostTensor qkv = randomTensor({1, 1152, 1, 97}, 8);
  Graph g;
  auto x = g.input("qkv", qkv.shape);
  g.output("y", g.attention(x, x, x, p));
  Executor exec(context(), g, poisoned());
  const HostTensor first = exec.run({{"qkv", qkv}}).at("y");
  CHECK(sameBits(first, exec.run({{"qkv", qkv}}).at("y")));
}

TEST_CASE("attention rejects mismatched token matrices and offsets with clear messages") {
  Graph g;
  auto q = g.input("q", {1, 64, 1, 10});
  auto k = g.input("k", {1, 64, 1, 12});
  auto v = g.input("v", {1, 64, 1, 13});
  CHECK_THROWS_WITH(g.attention(q, k, v, {.heads = 1, .dim = 64}, "attn_a"),
                    doctest::Contains("attn_a: k has 12 tokens but v has 13"));
  CHECK_THROWS_WITH(g.attention(q, k, k, {.heads = 1, .dim = 64, .kOffset = 4}, "attn_b"),
                    doctest::Contains("attn_b: channels [offset, offset + 64) exceed q 1x64x1x10, k 1x64x1x12"));
  CHECK_THROWS_WITH(g.attention(q, k, k, {.heads = 1, .dim = 32, .vOffset = 2}, "attn_c"),
                    doctest::Contains("attn_c: dim and channel offsets must be non-negative multiples of 4"));
  CHECK_THROWS_WITH(g.attention(q, k, k, {.heads = 5, .dim = 64}, "attn_d"),
                    doctest::Contains("attn_d: dim 64 must be a positive multiple of heads 5"));
  auto k2 = g.input("k2", {2, 64, 1, 12});
  CHECK_THROWS_WITH(g.attention(q, k2, k2, {.heads = 1, .dim = 64}, "attn_e"),
                    doctest::Contains("attn_e: q, k, v batch sizes differ: 1x64x1x10, 2x64x1x12, 2x64x1x12"));
  auto image = g.input("image", {1, 64, 2, 5});
  CHECK_THROWS_WITH(g.attention(image, k, k, {.heads = 1, .dim = 64}, "attn_f"),
                    doctest::Contains("attn_f: q, k, v must be token matrices {B, C, 1, N}"));
}

TEST_CASE("attention with a head dim the kernel cannot hold is rejected at compile") {
  Graph g;
  auto q = g.input("q", {1, 8, 1, 10});
  g.output("y", g.attention(q, q, q, {.heads = 4, .dim = 8}, "attn_narrow"));
  CHECK_THROWS_WITH(Executor(context(), g),
                    doctest::Contains("attn_narrow: head dim 2 (dim 8 / 4 heads); the kernel supports multiples of 4"));
}
