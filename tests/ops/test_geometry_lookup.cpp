// IGEV's geometry lookup: its kernel cases (ops/geometry_lookup_cases.cpp), zeros read outside
// the volume, and the builder's checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

namespace {

HostTensor runLookup(const HostTensor& geo, const HostTensor& corr, const HostTensor& disp, int levels, int radius) {
  Graph g;
  g.output("f", g.geometryLookup(g.input("geo", geo.shape), g.input("corr", corr.shape), g.input("disp", disp.shape),
                                 levels, radius));
  Executor exec(context(), g, poisoned());
  return exec.run({{"geo", geo}, {"corr", corr}, {"disp", disp}}).at("f");
}

}  // namespace

TEST_CASE("geometry lookup matches the reference on its kernel cases") { checkKernelCases(OpKind::GeometryLookup); }

TEST_CASE("geometry lookup reads zero outside the volume: taps below 0 and past the depth") {
  Shape geo{1, 4, 1, 3};
  geo.d = 8;
  const HostTensor disp({1, 1, 1, 3}, {-20.0f, 40.0f, 0.0f});
  // channels: 4 groups x 3 taps, then 3 corr taps
  const HostTensor f = runLookup(HostTensor(geo, 1.0f), randomTensor({1, 3, 1, 3}, 14, -8.0f, 8.0f), disp, 1, 1);
  for (int64_t c = 0; c < 12; ++c) {
    CAPTURE(c);
    CHECK(f.at(0, c, 0, 0) == 0.0f);
    CHECK(f.at(0, c, 0, 1) == 0.0f);
    CHECK(f.at(0, c, 0, 2) == (c % 3 == 0 ? 0.0f : 1.0f));  // d = 0: taps -1, 0, 1
  }
}

TEST_CASE("geometry lookup rejects mismatched correlation and disparity, and levels that do not fit") {
  Graph g;
  Shape geoShape{1, 8, 4, 6};
  geoShape.d = 8;
  auto geo = g.input("geo", geoShape);
  auto corr = g.input("corr", {1, 6, 4, 6});
  auto disp = g.input("disp", {1, 1, 4, 6});
  CHECK_THROWS_WITH(g.geometryLookup(geo, g.input("c2", {1, 6, 4, 7}), disp, 2, 4, "geo_a"),
                    "geo_a: corr 1x6x4x7 does not fit geo 1x8x8x4x6; expected {N, W, H, W} = 1x6x4x6");
  CHECK_THROWS_WITH(g.geometryLookup(geo, corr, g.input("d2", {1, 2, 4, 6}), 2, 4, "geo_b"),
                    "geo_b: disp 1x2x4x6 does not fit geo 1x8x8x4x6; expected {N, 1, H, W} = 1x1x4x6");
  CHECK_THROWS_WITH(g.geometryLookup(geo, corr, g.input("d3", {2, 1, 4, 6}), 2, 4, "geo_c"),
                    "geo_c: disp 2x1x4x6 does not fit geo 1x8x8x4x6; expected {N, 1, H, W} = 1x1x4x6");
  CHECK_THROWS_WITH(g.geometryLookup(geo, corr, disp, 0, 4, "geo_d"), "geo_d: levels must be 1 to 4, got 0");
  CHECK_THROWS_WITH(g.geometryLookup(geo, corr, disp, 5, 4, "geo_e"), "geo_e: levels must be 1 to 4, got 5");
  CHECK_THROWS_WITH(g.geometryLookup(geo, corr, disp, 4, 4, "geo_f"),
                    "geo_f: 4 levels pool depth 8 or width 6 to nothing (each level halves them, rounding down)");
  CHECK_THROWS_WITH(g.geometryLookup(geo, corr, disp, 2, -1, "geo_g"), "geo_g: radius must be at least 0, got -1");
  CHECK(g.shape(g.geometryLookup(geo, corr, disp, 2, 4, "geo_h")).str() == "1x162x4x6");
}

TEST_CASE("correlation lookup rejects what is not a correlation and its disparity, and levels that do not fit") {
  Graph g;
  auto corr = g.input("corr", {1, 6, 4, 6});
  auto disp = g.input("disp", {1, 1, 4, 6});
  CHECK_THROWS_WITH(g.correlationLookup(g.input("c2", {1, 5, 4, 6}), disp, 2, 4, "corr_a"),
                    "corr_a: corr 1x5x4x6 is not an all-pairs correlation {N, W, H, W}");
  CHECK_THROWS_WITH(g.correlationLookup(corr, g.input("d2", {1, 1, 4, 5}), 2, 4, "corr_b"),
                    "corr_b: disp 1x1x4x5 does not fit corr 1x6x4x6; expected {N, 1, H, W} = 1x1x4x6");
  CHECK_THROWS_WITH(g.correlationLookup(corr, disp, 5, 4, "corr_c"), "corr_c: levels must be 1 to 4, got 5");
  CHECK_THROWS_WITH(g.correlationLookup(corr, disp, 4, 4, "corr_d"),
                    "corr_d: 4 levels pool width 6 to nothing (each level halves it, rounding down)");
  CHECK_THROWS_WITH(g.correlationLookup(corr, disp, 2, -1, "corr_e"), "corr_e: radius must be at least 0, got -1");
  CHECK(g.shape(g.correlationLookup(corr, disp, 3, 4, "corr_f")).str() == "1x27x4x6");
}
