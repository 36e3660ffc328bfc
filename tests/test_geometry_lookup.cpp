// IGEV's geometry lookup against the C++ reference, which builds both pyramids explicitly as
// avg_pool1d does while the kernel pools on the fly: bit for bit on lavapipe (same fp32 ops,
// no FMA), within a tolerance elsewhere. NaN-poisoned memory; disparities negative, past the
// depth and near integers; group counts and widths off the texel size; batch 2; 1 to 4 levels.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

struct Inputs {
  HostTensor geo, corr, disp;
};

Inputs makeInputs(int64_t n, int64_t groups, int64_t depth, int64_t h, int64_t w, float dispLo, float dispHi,
                  uint32_t seed) {
  Shape geo{n, groups, h, w};
  geo.d = depth;
  return {randomTensor(geo, seed), randomTensor({n, w, h, w}, seed + 1, -8.0f, 8.0f),
          randomTensor({n, 1, h, w}, seed + 2, dispLo, dispHi)};
}

struct Run {
  HostTensor feat, probe;
};

Run runLookup(const Inputs& in, int levels, int radius) {
  Graph g;
  auto f = g.geometryLookup(g.input("geo", in.geo.shape), g.input("corr", in.corr.shape),
                            g.input("disp", in.disp.shape), levels, radius);
  g.output("f", f);
  g.output("probe", paddingProbe(g, f, "probe"));
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"geo", in.geo}, {"corr", in.corr}, {"disp", in.disp}});
  return {out.at("f"), out.at("probe")};
}

void checkAgainstReference(const Inputs& in, int levels, int radius) {
  const Run got = runLookup(in, levels, radius);
  const HostTensor want = cogstereo::ops::referenceGeometryLookup(in.geo, in.corr, in.disp, levels, radius);
  const Comparison cmp = compare(got.feat, want, {1e-5, 1e-5});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
  if (isLavapipe()) CHECK(sameBits(got.feat, want));
  CHECK(allFinite(got.probe));
}

}  // namespace

TEST_CASE("geometry lookup matches the explicit-pyramid reference") {
  struct Case {
    const char* name;
    int64_t n, groups, depth, h, w;
    int levels, radius;
    float dispLo, dispHi;
  };
  const Case cases[] = {
      {"IGEV: 8 groups, 48 deep, levels 2, radius 4", 1, 8, 48, 4, 40, 2, 4, -6.0f, 54.0f},
      {"5 groups (channels straddle texels), odd sizes, levels 3, batch 2", 2, 5, 7, 3, 9, 3, 1, -2.0f, 9.0f},
      {"1 group, radius 0, one level", 1, 1, 3, 2, 5, 1, 0, -1.5f, 4.5f},
      {"4 levels, 17 deep, 19 wide", 1, 4, 17, 2, 19, 4, 2, -3.0f, 20.0f},
      {"tiny IGEV: 8 groups, 16 deep, levels 2, radius 2", 1, 8, 16, 3, 24, 2, 2, 0.0f, 16.0f},
  };
  for (const Case& c : cases) {
    const std::string name = c.name;
    CAPTURE(name);
    checkAgainstReference(makeInputs(c.n, c.groups, c.depth, c.h, c.w, c.dispLo, c.dispHi, 7), c.levels, c.radius);
  }
}

TEST_CASE("geometry lookup at integer disparities and just below them, where d/2^i + j rounds across an integer") {
  Inputs in = makeInputs(1, 8, 24, 2, 12, 0.0f, 1.0f, 11);
  const float values[] = {0.0f,  1.0f,       3.0f,         0.99999994f, 2.9999998f, 5.9999995f,
                          23.0f, 22.999998f, -0.99999994f, 11.999999f,  7.5f,       -4.0f};
  for (size_t k = 0; k < in.disp.data.size(); ++k) in.disp.data[k] = values[k % std::size(values)];
  checkAgainstReference(in, 2, 4);
}

TEST_CASE("geometry lookup reads zero outside the volume: taps below 0 and past the depth") {
  Inputs in = makeInputs(1, 4, 8, 1, 3, 0.0f, 1.0f, 13);
  in.geo = HostTensor(in.geo.shape, 1.0f);
  in.disp.data = {-20.0f, 40.0f, 0.0f};
  const HostTensor f = runLookup(in, 1, 1).feat;  // channels: 4 groups x 3 taps, then 3 corr taps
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
