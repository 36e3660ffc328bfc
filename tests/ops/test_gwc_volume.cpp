// Group-wise correlation volume: its kernel cases (ops/gwc_volume_cases.cpp), zeros where the
// right image has no pixel, and the builder's checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

namespace {

HostTensor runGwc(const HostTensor& l, const HostTensor& r, int groups, int disparities) {
  Graph g;
  g.output("v", g.gwcVolume(g.input("l", l.shape), g.input("r", r.shape), groups, disparities));
  Executor exec(context(), g, poisoned());
  return exec.run({{"l", l}, {"r", r}}).at("v");
}

}  // namespace

TEST_CASE("gwc volume matches the reference on its kernel cases") { checkKernelCases(OpKind::GwcVolume); }

TEST_CASE("gwc volume is exactly zero where x < d, including disparities past the width") {
  const Shape s{1, 8, 2, 6};
  const HostTensor got = runGwc(HostTensor(s, 1.5f), HostTensor(s, 2.0f), 2, 9);
  for (int64_t g = 0; g < 2; ++g)
    for (int64_t z = 0; z < 9; ++z)
      for (int64_t y = 0; y < 2; ++y)
        for (int64_t x = 0; x < 6; ++x) {
          CAPTURE(z);
          CAPTURE(x);
          CHECK(got.at(0, g, z, y, x) == (x < z ? 0.0f : 3.0f));
        }
}

TEST_CASE("gwc volume rejects unequal features, groups that do not divide C and no disparities") {
  Graph g;
  auto a = g.input("a", {1, 12, 4, 8});
  auto b = g.input("b", {1, 12, 4, 9});
  CHECK_THROWS_WITH(g.gwcVolume(a, b, 4, 8, "gwc_a"),
                    "gwc_a: left 1x12x4x8 and right 1x12x4x9 must have the same shape");
  CHECK_THROWS_WITH(g.gwcVolume(a, a, 5, 8, "gwc_b"),
                    "gwc_b: 12 channels do not split into 5 groups (C % groups must be 0)");
  CHECK_THROWS_WITH(g.gwcVolume(a, a, 0, 8, "gwc_c"),
                    "gwc_c: 12 channels do not split into 0 groups (C % groups must be 0)");
  CHECK_THROWS_WITH(g.gwcVolume(a, a, 4, 0, "gwc_d"), "gwc_d: disparities must be at least 1, got 0");
  const TensorRef v = g.gwcVolume(a, a, 4, 8, "gwc_e");
  CHECK(g.shape(v).str() == "1x4x8x4x8");
  CHECK_THROWS_WITH(g.gwcVolume(v, v, 4, 8, "gwc_f"),
                    "gwc_f: input 0 is the volume 1x4x8x4x8; gwc_volume takes images (depth 1)");
}
