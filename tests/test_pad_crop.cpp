// Replicate padding (IGEV's InputPadder) and cropping against the C++ reference: copies, so
// bit for bit, and a pad followed by the matching crop gives the input back.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

TEST_CASE("pad replicates the edges, bit for bit, and crop takes the window back") {
  struct Case {
    Shape shape;
    int top, bottom, left, right;
  };
  const Case cases[] = {
      {{1, 3, 500, 741}, 6, 6, 13, 14},  // Middlebury Motorcycle at quarter size to 512x768
      {{2, 5, 7, 9}, 0, 3, 2, 0},        // batch 2, channels not a multiple of 4, asymmetric
      {{1, 1, 1, 1}, 2, 1, 0, 3},        // one pixel replicated everywhere
      {{1, 4, 6, 5}, 0, 0, 0, 0},        // no padding: a copy
  };
  for (const Case& c : cases) {
    CAPTURE(c.shape.str());
    const HostTensor x = randomTensor(c.shape, 5);
    Graph g;
    auto in = g.input("x", c.shape);
    auto padded = g.pad(in, c.top, c.bottom, c.left, c.right, PadMode::Replicate);
    g.output("padded", padded);
    g.output("back", g.crop(padded, c.top, c.left, c.shape.h, c.shape.w));
    g.output("inner", g.crop(in, c.shape.h / 3, c.shape.w / 4, c.shape.h - c.shape.h / 3, (c.shape.w + 1) / 2));
    g.output("probe", paddingProbe(g, padded, "probe"));
    Executor exec(context(), g, poisoned());
    const auto out = exec.run({{"x", x}});
    CHECK(sameBits(out.at("padded"), cogstereo::ops::referencePad(x, c.top, c.bottom, c.left, c.right)));
    CHECK(sameBits(out.at("back"), x));
    CHECK(sameBits(out.at("inner"),
                   cogstereo::ops::referenceCrop(x, static_cast<int>(c.shape.h / 3), static_cast<int>(c.shape.w / 4),
                                                 c.shape.h - c.shape.h / 3, (c.shape.w + 1) / 2)));
    CHECK(allFinite(out.at("probe")));
  }
}

TEST_CASE("pad and crop reject negative amounts, windows outside the image and volumes") {
  Graph g;
  auto x = g.input("x", {1, 3, 4, 6});
  CHECK_THROWS_WITH(g.pad(x, 1, -1, 0, 0, PadMode::Replicate, "pad_a"),
                    "pad_a: pads (top 1, bottom -1, left 0, right 0) must not be negative");
  CHECK_THROWS_WITH(g.crop(x, 1, 0, 4, 6, "crop_a"), "crop_a: rows [1, 5) and columns [0, 6) are not inside 1x3x4x6");
  CHECK_THROWS_WITH(g.crop(x, 0, -1, 2, 2, "crop_b"), "crop_b: rows [0, 2) and columns [-1, 1) are not inside 1x3x4x6");
  CHECK_THROWS_WITH(g.crop(x, 0, 0, 0, 2, "crop_c"), "crop_c: rows [0, 0) and columns [0, 2) are not inside 1x3x4x6");
  Shape volume{1, 2, 4, 6};
  volume.d = 3;
  CHECK_THROWS_WITH(g.pad(g.input("v", volume), 1, 1, 1, 1, PadMode::Replicate, "pad_v"),
                    "pad_v: input 0 is the volume 1x2x3x4x6; pad takes images (depth 1)");
  CHECK(g.shape(g.pad(x, 1, 2, 3, 4, PadMode::Replicate)) == Shape{1, 3, 7, 13});
  CHECK(g.shape(g.crop(x, 1, 2, 3, 4)) == Shape{1, 3, 3, 4});
}
