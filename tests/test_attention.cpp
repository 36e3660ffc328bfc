// Fused attention against the double-precision C++ reference: self-attention (ViT-S heads),
// cross-attention (Nq != Nk), a fused QKV tensor, batches, large scores and a single key.
//
// Tolerance: |gpu - ref| <= 1e-5 * max|ref| for every element (the reference is double, so this
// bounds the kernel's own fp32 error). Each output is a convex combination of v, and its error
// comes from the scores: an absolute score error d moves a softmax weight by a factor e^d, and
// d grows with |score| (a dh-term fp32 dot product: ~ |score| * sqrt(dh) * 2^-24). With the
// default scale the scores here stay below 1.6 and the worst error measured on lavapipe is
// 7e-7 of max|ref|. The large-score case lets the bound grow with |score|: 1e-5 * 90 / 8 =
// 1.1e-4 of max|ref| (measured 4.3e-6).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

struct AttentionCase {
  const char* name;
  int64_t batch, nq, nk;
  AttentionParams p;
};

double maxAbs(const HostTensor& t) {
  double m = 0.0;
  for (float v : t.data) m = std::max(m, static_cast<double>(std::fabs(v)));
  return m;
}

HostTensor runAttention(const HostTensor& q, const HostTensor& k, const HostTensor& v, const AttentionParams& p) {
  Graph g;
  g.output("y", g.attention(g.input("q", q.shape), g.input("k", k.shape), g.input("v", v.shape), p));
  Executor exec(context(), g, poisoned());
  return exec.run({{"q", q}, {"k", k}, {"v", v}}).at("y");
}

void checkAgainstReference(const HostTensor& q, const HostTensor& k, const HostTensor& v, const AttentionParams& p,
                           double relTol) {
  const HostTensor y = runAttention(q, k, v, p);
  const HostTensor r = cogstereo::ops::referenceAttention(q, k, v, p);
  const Comparison cmp = compare(y, r, {relTol * maxAbs(r), 0.0});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
}

}  // namespace

TEST_CASE("attention matches the reference on self- and cross-attention shapes") {
  const AttentionCase cases[] = {
      {"ViT-S, 50 tokens", 1, 50, 50, {.heads = 6, .dim = 384}},
      {"ViT-S, 197 tokens", 1, 197, 197, {.heads = 6, .dim = 384}},
      {"cross, 1 head x 128", 1, 300, 77, {.heads = 1, .dim = 128}},
      {"head dim 16, batch 2, explicit scale", 2, 70, 33, {.heads = 2, .scale = 0.3f, .dim = 32}},
      {"one key", 1, 40, 1, {.heads = 2, .dim = 64}},
      {"one query", 2, 1, 19, {.heads = 1, .dim = 64}},
  };
  for (const AttentionCase& c : cases) {
    CAPTURE(c.name);
    const HostTensor q = randomTensor({c.batch, c.p.dim, 1, c.nq}, 1);
    const HostTensor k = randomTensor({c.batch, c.p.dim, 1, c.nk}, 2);
    const HostTensor v = randomTensor({c.batch, c.p.dim, 1, c.nk}, 3);
    checkAgainstReference(q, k, v, c.p, 1e-5);
  }
}

TEST_CASE("attention reads q, k and v from one fused QKV tensor through channel offsets") {
  // ViT's qkv linear layer gives {B, 3 * dim, 1, N}: q, k, v at channel offsets 0, dim, 2 dim.
  const AttentionParams p{.heads = 6, .dim = 384, .qOffset = 0, .kOffset = 384, .vOffset = 768};
  const HostTensor qkv = randomTensor({2, 1152, 1, 61}, 4);
  checkAgainstReference(qkv, qkv, qkv, p, 1e-5);
  // Offsets need not follow the q, k, v order, nor start at 0.
  const AttentionParams shuffled{.heads = 2, .dim = 32, .qOffset = 68, .kOffset = 4, .vOffset = 36};
  checkAgainstReference(qkv, qkv, qkv, shuffled, 1e-5);
}

TEST_CASE("attention stays finite and accurate with scores up to +-90") {
  // exp(90) overflows fp32: only the running max subtraction keeps the softmax finite. The
  // scale stretches the largest |q . k| to exactly 90.
  const HostTensor q = randomTensor({1, 64, 1, 45}, 5);
  const HostTensor k = randomTensor({1, 64, 1, 300}, 6);
  const HostTensor v = randomTensor({1, 64, 1, 300}, 7);
  double maxDot = 0.0;
  for (int64_t n = 0; n < 45; ++n)
    for (int64_t m = 0; m < 300; ++m) {
      double s = 0.0;
      for (int64_t c = 0; c < 64; ++c) s += q.at(0, c, 0, n) * k.at(0, c, 0, m);
      maxDot = std::max(maxDot, std::fabs(s));
    }
  const float maxScore = 90.0f;
  const AttentionParams p{.heads = 1, .scale = static_cast<float>(maxScore / maxDot), .dim = 64};
  checkAgainstReference(q, k, v, p, 1e-5 * maxScore / 8.0);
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
