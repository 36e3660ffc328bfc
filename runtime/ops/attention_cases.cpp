// Fused attention against the double-precision reference: self-attention (ViT-S heads),
// cross-attention (Nq != Nk), one fused QKV tensor read through channel offsets in and out of
// order, batches, a single key or query, and scores up to +-90.
//
// Tolerance: |gpu - ref| <= 1e-5 * max|ref| for every element (the reference is double, so this
// bounds the kernel's own fp32 error). Each output is a convex combination of v, and its error
// comes from the scores: an absolute score error d moves a softmax weight by a factor e^d, and
// d grows with |score| (a dh-term fp32 dot product: ~ |score| * sqrt(dh) * 2^-24). With the
// default scale the scores here stay below 1.6 and the worst error measured on lavapipe is
// 7e-7 of max|ref|. The large-score case lets the bound grow with |score|: 1e-5 * 90 / 8 =
// 1.1e-4 of max|ref| (measured 2.5e-6).
#include <algorithm>
#include <cmath>
#include <string>

#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

// Within a fraction of max|ref|; softmax's exp and division: random data only, never bit for
// bit. Each case runs with keys and values read from memory and staged in shared memory.
KernelCase withinOfMaxRef(std::string name, std::function<void(CaseGraph&)> build, double fraction) {
  return {.name = std::move(name),
          .build = std::move(build),
          .rule = {.tolerance = {fraction, 0.0}, .atolOfRange = true, .exactEqual = false, .equalWithoutFma = false},
          .fills = {Fill::Random},
          .variants = sharedMemoryVariants({})};
}

KernelCase attentionCase(std::string name, int64_t batch, int64_t nq, int64_t nk, AttentionParams p) {
  return withinOfMaxRef(
      std::move(name),
      [=](CaseGraph& cg) {
        const TensorRef q = cg.input("q", {batch, p.dim, 1, nq});
        const TensorRef k = cg.input("k", {batch, p.dim, 1, nk}), v = cg.input("v", {batch, p.dim, 1, nk});
        cg.output("y", cg.graph.attention(q, k, v, p));
      },
      1e-5);
}

// ViT's qkv linear layer gives {B, 3 * dim, 1, N}: q, k and v are channel ranges of one tensor.
KernelCase fusedCase(std::string name, AttentionParams p) {
  return withinOfMaxRef(
      std::move(name),
      [=](CaseGraph& cg) {
        const TensorRef qkv = cg.input("qkv", {2, 1152, 1, 61});
        cg.output("y", cg.graph.attention(qkv, qkv, qkv, p));
      },
      1e-5);
}

// exp(90) overflows fp32: only the running max subtraction keeps the softmax finite. The scale
// stretches the largest |q . k| to exactly 90.
KernelCase largeScores() {
  constexpr double kMaxScore = 90.0;
  return withinOfMaxRef(
      "scores up to +-90",
      [](CaseGraph& cg) {
        const HostTensor q = cg.data({1, 64, 1, 45}), k = cg.data({1, 64, 1, 300});
        double maxDot = 0.0;
        for (int64_t n = 0; n < 45; ++n)
          for (int64_t m = 0; m < 300; ++m) {
            double s = 0.0;
            for (int64_t c = 0; c < 64; ++c) s += q.at(0, c, 0, n) * k.at(0, c, 0, m);
            maxDot = std::max(maxDot, std::fabs(s));
          }
        const AttentionParams p{.heads = 1, .scale = static_cast<float>(kMaxScore / maxDot), .dim = 64};
        cg.output("y", cg.graph.attention(cg.input("q", q), cg.input("k", k), cg.input("v", {1, 64, 1, 300}), p));
      },
      1e-5 * kMaxScore / 8.0);
}

}  // namespace

std::vector<KernelCase> kernelCasesAttention() {
  return {
      attentionCase("ViT-S, 50 tokens", 1, 50, 50, {.heads = 6, .dim = 384}),
      attentionCase("ViT-S, 197 tokens", 1, 197, 197, {.heads = 6, .dim = 384}),
      attentionCase("cross, 1 head x 128", 1, 300, 77, {.heads = 1, .dim = 128}),
      attentionCase("head dim 16, batch 2, explicit scale", 2, 70, 33, {.heads = 2, .scale = 0.3f, .dim = 32}),
      attentionCase("one key", 1, 40, 1, {.heads = 2, .dim = 64}),
      attentionCase("one query", 2, 1, 19, {.heads = 1, .dim = 64}),
      fusedCase("fused QKV, ViT-S", {.heads = 6, .dim = 384, .qOffset = 0, .kOffset = 384, .vOffset = 768}),
      // Offsets need not follow the q, k, v order, nor start at 0.
      fusedCase("fused QKV, offsets out of order", {.heads = 2, .dim = 32, .qOffset = 68, .kOffset = 4, .vOffset = 36}),
      largeScores(),
  };
}

}  // namespace cogstereo::check
