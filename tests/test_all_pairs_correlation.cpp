// All-pairs correlation (IGEV's unscaled bmm per row) against the C++ reference on
// NaN-poisoned memory: bit for bit on exact-arithmetic inputs everywhere, and on random ones
// on lavapipe (same channel order, no FMA); widths and channel counts off the 8 x 16 tile.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

struct Run {
  HostTensor corr, probe;
};

Run runCorrelation(const HostTensor& l, const HostTensor& r) {
  Graph g;
  auto c = g.allPairsCorrelation(g.input("l", l.shape), g.input("r", r.shape));
  g.output("c", c);
  g.output("probe", paddingProbe(g, c, "probe"));
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"l", l}, {"r", r}});
  return {out.at("c"), out.at("probe")};
}

}  // namespace

TEST_CASE("all-pairs correlation matches the reference bit for bit") {
  const std::pair<const char*, Shape> cases[] = {
      {"IGEV: 96 ch, 160 wide, 3 rows", {1, 96, 3, 160}},
      {"batch 2, 5 ch, 13 wide (partial tiles, padding lanes)", {2, 5, 3, 13}},
      {"1 ch, 1 wide", {1, 1, 2, 1}},
      {"7 ch, 17 wide, 4 rows", {1, 7, 4, 17}},
      {"33 ch, 42 wide", {1, 33, 2, 42}},
  };
  for (const auto& [label, shape] : cases) {
    const char* name = label;  // CAPTURE's lambda cannot take a binding in Clang 14
    CAPTURE(name);
    for (bool exact : {true, false}) {
      CAPTURE(exact);
      const HostTensor l = exact ? exactTensor(shape, 4) : randomTensor(shape, 4);
      const HostTensor r = exact ? exactTensor(shape, 5) : randomTensor(shape, 5);
      const Run got = runCorrelation(l, r);
      const HostTensor want = cogstereo::ops::referenceAllPairsCorrelation(l, r);
      const Comparison cmp = compare(got.corr, want, {1e-5, 1e-5});
      CHECK_MESSAGE(cmp.violations == 0, cmp.str());
      if (exact || isLavapipe()) CHECK(sameBits(got.corr, want));
      CHECK(allFinite(got.probe));
    }
  }
}

TEST_CASE("all-pairs correlation rejects unequal features, and an output past one storage binding at compile") {
  Graph g;
  CHECK_THROWS_WITH(g.allPairsCorrelation(g.input("a", {1, 8, 4, 6}), g.input("b", {1, 8, 5, 6}), "corr_a"),
                    "corr_a: left 1x8x4x6 and right 1x8x5x6 must have the same shape");
  // {1, W, H, W} grows with W^2: 2048 wide is 16 MiB per row of H.
  const DeviceInfo& dev = context().device();
  const int64_t w = 2048, h = static_cast<int64_t>(dev.maxStorageBufferRange / (uint64_t{16} << 20)) + 1;
  Graph big;
  big.output("c", big.allPairsCorrelation(big.input("l", {1, 4, h, w}), big.input("r", {1, 4, h, w}), "corr_big"));
  try {
    Executor exec(context(), big);
    FAIL("compile accepted a correlation larger than maxStorageBufferRange");
  } catch (const Error& e) {
    const std::string msg = e.what();
    CAPTURE(msg);
    CHECK(msg.find("node 'corr_big' writes tensor 'corr_big:out'") != std::string::npos);
    CHECK(msg.find("(maxStorageBufferRange)") != std::string::npos);
  }
}
