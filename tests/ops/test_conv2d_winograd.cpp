// Winograd F(4x4, 3x3) against the reference accumulated in double. Winograd rounds
// differently from the direct sum (the transforms scale by up to 8 per dimension), so the rule
// is a tolerance scaled to the reduction length K = 9 * Cin:
//   |gpu - ref| <= K * 4e-7 * (1 + |ref|)
// (random data in [-1, 1], weights in [-0.5, 0.5]; observed: at most 0.35 of it, K = 144 and
// 1152). All on NaN-poisoned memory, so a tile or lane left unwritten fails.
#include <doctest/doctest.h>

#include "graph/memory_plan.hpp"
#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

const Conv2dParams kSame{.padH = 1, .padW = 1};

struct WinogradCase {
  const char* name;
  Shape x;
  int cout;
  ActivationSpec act;
  int residualChannels = 0, residualOffset = 0;  // 0 channels: plain conv2d
};

const WinogradCase kCases[] = {
    {"16->16 @8x8, whole tiles", {1, 16, 8, 8}, 16, {}},
    {"odd sizes 20->18 @13x17, ReLU", {1, 20, 13, 17}, 18, {Activation::ReLU}},
    {"batch 2, 17->22 @9x6, LeakyReLU", {2, 17, 9, 6}, 22, {Activation::LeakyReLU, 0.1f}},
    {"128->128 @12x10", {1, 128, 12, 10}, 128, {}},
    {"residual 32->30 @11x7 at offset 256 of 384, sigmoid", {1, 32, 11, 7}, 30, {Activation::Sigmoid}, 384, 256},
    {"batch 2, residual 24->16 @5x9 at offset 0, tanh", {2, 24, 5, 9}, 16, {Activation::Tanh}, 16, 0},
};

struct Data {
  HostTensor x, w, b, r;
};

Data makeData(const WinogradCase& c, uint32_t seed) {
  Data d{randomTensor(c.x, seed),
         randomTensor({c.cout, c.x.c, 3, 3}, seed + 1, -0.5f, 0.5f),
         randomTensor({1, c.cout, 1, 1}, seed + 2),
         {}};
  if (c.residualChannels) d.r = randomTensor({c.x.n, c.residualChannels, c.x.h, c.x.w}, seed + 3);
  return d;
}

HostTensor runWinograd(const WinogradCase& c, const Data& d, CompileOptions o) {
  Graph g;
  auto x = g.input("x", c.x);
  auto w = g.constant("w", d.w);
  auto b = g.constant("b", d.b);
  std::map<std::string, HostTensor> inputs{{"x", d.x}};
  TensorRef y;
  if (c.residualChannels) {
    y = g.conv2dAdd(x, w, b, g.input("r", d.r.shape), c.residualOffset, kSame, c.act);
    inputs["r"] = d.r;
  } else {
    y = g.conv2d(x, w, b, kSame, c.act);
  }
  g.output("y", y);
  // The 1x1 probe turns NaN left in y's padding lanes into NaN in its output.
  g.output("probe", paddingProbe(g, y, "probe"));
  Executor exec(context(), g, o);
  auto out = exec.run(inputs);
  CHECK(allFinite(out.at("probe")));
  return out.at("y");
}

HostTensor referenceInDouble(const WinogradCase& c, const Data& d) {
  return cogstereo::ops::referenceConv2dInDouble(d.x, d.w, &d.b, kSame, c.act, c.residualChannels ? &d.r : nullptr,
                                                 c.residualOffset);
}

CompileOptions winograd(bool on) {
  CompileOptions o = poisoned();
  o.winograd = on;
  return o;
}

Tolerance toleranceFor(int64_t cin) {
  const double k = 9.0 * static_cast<double>(cin);
  return {k * 4e-7, k * 4e-7};
}

}  // namespace

TEST_CASE("Winograd conv2d matches the double reference within a K-scaled tolerance") {
  for (const WinogradCase& c : kCases) {
    CAPTURE(c.name);
    const Data d = makeData(c, 11);
    const HostTensor y = runWinograd(c, d, winograd(true)), ref = referenceInDouble(c, d);
    const Comparison cmp = compare(y, ref, toleranceFor(c.x.c));
    CHECK_MESSAGE(cmp.violations == 0, cmp.str());
    // The shared-memory GEMM (GPUs) sums in the same order: on lavapipe, the same bits.
    CompileOptions shared = winograd(true);
    shared.useSharedMemory = true;
    if (isLavapipe()) CHECK(sameBits(y, runWinograd(c, d, shared)));
    // It really is another summation: the exact GEMM path gives other bits somewhere.
    if (c.x.c >= 32) CHECK(mismatches(y, runWinograd(c, d, winograd(false))) > 0);
  }
}

TEST_CASE("Winograd conv2d covers the image in several chunks when scratch is limited") {
  // A 256 KiB arena holds the scratch of 56 tiles (36 positions x 8 vec4 each): the 99 tiles of
  // a 36x44 image take 2 chunks, the second one partial.
  const WinogradCase c{"chunked 32->28 @36x44", {1, 32, 36, 44}, 28, {Activation::ReLU}};
  const Data d = makeData(c, 21);
  CompileOptions o = winograd(true);
  o.maxArenaBytes = 256 << 10;
  const HostTensor chunked = runWinograd(c, d, o);
  const Comparison cmp = compare(chunked, referenceInDouble(c, d), toleranceFor(c.x.c));
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
  // Chunks change nothing about each tile's sum: the same bits as one chunk.
  CHECK(sameBits(chunked, runWinograd(c, d, winograd(true))));
}

TEST_CASE("Winograd conv2d gives the same bits run after run") {
  const WinogradCase& c = kCases[2];
  const Data d = makeData(c, 31);
  Graph g;
  g.output("y", g.conv2d(g.input("x", c.x), g.constant("w", d.w), g.constant("b", d.b), kSame, c.act));
  Executor exec(context(), g, winograd(true));
  const HostTensor first = exec.run({{"x", d.x}}).at("y");
  CHECK(sameBits(first, exec.run({{"x", d.x}}).at("y")));
}

TEST_CASE("Winograd scratch is planned by lifetime and shares bytes with dead tensors") {
  // Three Winograd convs in a chain: each node's two scratch buffers live at that node only.
  Graph g;
  TensorRef t = g.input("x", {1, 16, 16, 16});
  for (int i = 0; i < 3; ++i)
    t = g.conv2d(t, g.constant("w" + std::to_string(i), randomTensor({16, 16, 3, 3}, 40 + i)), std::nullopt, kSame, {},
                 "conv" + std::to_string(i));
  g.output("y", t);
  Executor exec(context(), g, winograd(true));
  const MemoryPlan& plan = exec.memoryPlan();
  int scratch = 0;
  for (const auto& s : plan.slots)
    if (s.tensor < 0) {
      ++scratch;
      CHECK(s.firstUse == s.scratchNode);
      CHECK(s.lastUse == s.scratchNode);
    }
  CHECK(scratch == 6);
  CHECK(cogstereo::graph::planIsSound(plan));
  CHECK(plan.totalBytes() < plan.unaliasedBytes());
}

TEST_CASE("the Winograd switch leaves layers it does not fit on the exact GEMM path") {
  // Stride 2, and a narrow 3x3 layer under the default rule: bit for bit the float reference.
  const Conv2dParams stride2{.strideH = 2, .strideW = 2, .padH = 1, .padW = 1};
  for (const auto& [shape, cout, params, force] :
       {std::tuple{Shape{1, 16, 9, 9}, 16, stride2, std::optional<bool>(true)},
        std::tuple{Shape{1, 8, 9, 9}, 16, kSame, std::optional<bool>()}}) {
    const HostTensor x = exactTensor(shape, 1), w = exactTensor({cout, shape.c, 3, 3}, 2);
    Graph g;
    g.output("y", g.conv2d(g.input("x", shape), g.constant("w", w), std::nullopt, params));
    CompileOptions o = poisoned();
    o.winograd = force;
    Executor exec(context(), g, o);
    CHECK(mismatches(exec.run({{"x", x}}).at("y"), cogstereo::ops::referenceConv2d(x, w, nullptr, params, {})) == 0);
  }
}
