// The ConvGRU gates against the C++ reference: the same multiplies and adds in the same order,
// so bit for bit. zr = cat[z, r]; with C not a multiple of 4 r's lanes straddle texels.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

void checkGates(int64_t n, int64_t c, int64_t h, int64_t w) {
  CAPTURE(n);
  CAPTURE(c);
  CAPTURE(h);
  CAPTURE(w);
  const HostTensor zr = randomTensor({n, 2 * c, h, w}, 1, 0.0f, 1.0f);  // sigmoid outputs
  const HostTensor hv = randomTensor({n, c, h, w}, 2);
  const HostTensor q = randomTensor({n, c, h, w}, 3);
  Graph g;
  auto zrIn = g.input("zr", zr.shape), hIn = g.input("h", hv.shape), qIn = g.input("q", q.shape);
  auto reset = g.gruReset(zrIn, hIn);
  auto update = g.gruUpdate(hIn, zrIn, qIn);
  g.output("reset", reset);
  g.output("update", update);
  g.output("probe_reset", paddingProbe(g, reset, "probe_reset"));
  g.output("probe_update", paddingProbe(g, update, "probe_update"));
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"zr", zr}, {"h", hv}, {"q", q}});
  CHECK(sameBits(out.at("reset"), cogstereo::ops::referenceGruReset(zr, hv)));
  CHECK(sameBits(out.at("update"), cogstereo::ops::referenceGruUpdate(hv, zr, q)));
  CHECK(allFinite(out.at("probe_reset")));
  CHECK(allFinite(out.at("probe_update")));
}

}  // namespace

TEST_CASE("gruReset and gruUpdate match the reference bit for bit") {
  checkGates(1, 128, 15, 20);  // IGEV's hidden state at 1/16 of 240x320
  checkGates(2, 8, 7, 9);      // batch 2, odd sizes
  checkGates(2, 5, 3, 7);      // C % 4 == 1: r starts in z's last texel
  checkGates(1, 6, 5, 5);      // C % 4 == 2
  checkGates(1, 3, 1, 11);     // C % 4 == 3
  checkGates(1, 1, 2, 2);      // one channel: z and r share a texel
}

TEST_CASE("gruUpdate is ((1 - z) * h) + (z * q), not a rearrangement") {
  // z = 0.1, h = 3, q = 0.3: (0.9 * 3) + 0.03 and h + z * (q - h) differ in fp32.
  const Shape hs{1, 4, 1, 1};
  HostTensor zr({1, 8, 1, 1}, 0.1f), h(hs, 3.0f), q(hs, 0.3f);
  Graph g;
  g.output("y", g.gruUpdate(g.input("h", hs), g.input("zr", zr.shape), g.input("q", hs)));
  Executor exec(context(), g, poisoned());
  const float expected = (1.0f - 0.1f) * 3.0f + 0.1f * 0.3f;
  CHECK(expected != 3.0f + 0.1f * (0.3f - 3.0f));
  CHECK(sameBits(exec.run({{"h", h}, {"zr", zr}, {"q", q}}).at("y"), HostTensor(hs, expected)));
}

TEST_CASE("the GRU gates reject zr, h and q that do not fit together") {
  Graph g;
  auto h = g.input("h", {1, 8, 4, 5});
  auto zrWrong = g.input("zr_wrong", {1, 12, 4, 5});
  auto zrSize = g.input("zr_size", {1, 16, 4, 6});
  auto zr = g.input("zr", {1, 16, 4, 5});
  auto qWrong = g.input("q_wrong", {2, 8, 4, 5});
  CHECK_THROWS_WITH(g.gruReset(zrWrong, h, "reset_a"),
                    "reset_a: zr 1x12x4x5 must be cat[z, r] of h 1x8x4x5: expected 1x16x4x5");
  CHECK_THROWS_WITH(g.gruUpdate(h, zrSize, h, "update_a"),
                    "update_a: zr 1x16x4x6 must be cat[z, r] of h 1x8x4x5: expected 1x16x4x5");
  CHECK_THROWS_WITH(g.gruUpdate(h, zr, qWrong, "update_b"), "update_b: q 2x8x4x5 must have h's shape 1x8x4x5");
  CHECK(g.shape(g.gruUpdate(h, zr, h)) == Shape{1, 8, 4, 5});
}
