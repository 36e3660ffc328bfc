// Pad and Crop: their kernel cases (ops/window_copy_cases.cpp), the references' pad followed
// by the matching crop giving the input back, and the builders' checks.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

TEST_CASE("pad matches the reference on its kernel cases") { checkKernelCases(OpKind::Pad); }

TEST_CASE("crop matches the reference on its kernel cases") { checkKernelCases(OpKind::Crop); }

TEST_CASE("the references' crop takes a replicate pad's window back") {
  // The crop cases compare the GPU's crop of its pad with these references; this makes that x.
  const HostTensor x = randomTensor({2, 5, 7, 9}, 5);
  const HostTensor padded = cogstereo::ops::referencePad(x, 1, 3, 2, 4);
  CHECK(padded.shape == Shape{2, 5, 11, 15});
  CHECK(sameBits(cogstereo::ops::referenceCrop(padded, 1, 2, 7, 9), x));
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
