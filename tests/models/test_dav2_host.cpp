// Depth-Anything-V2's host-side preprocessing and positional table against the goldens
// produced by the PyTorch reference (weights/make_goldens.py).
#include <doctest/doctest.h>

#include <cstring>

#include "cogstereo/weights.hpp"
#include "models/dav2_host.hpp"
#include "test_util.hpp"

using namespace testutil;
using namespace cogstereo::models;

namespace {
Image8 goldenImage(const WeightStore& g) {
  const WeightInfo* info = g.find("input.image_bgr");
  REQUIRE(info != nullptr);
  const std::vector<float> v = g.floats(info->name, info->shape);
  Image8 img;
  img.height = static_cast<int>(info->shape[0]);
  img.width = static_cast<int>(info->shape[1]);
  for (float f : v) img.bgr.push_back(static_cast<unsigned char>(f));
  return img;
}
}  // namespace

TEST_CASE("the network size follows upstream's lower-bound rule") {
  CHECK(dav2NetworkSize(480, 640, 518) == std::pair<int64_t, int64_t>{518, 686});
  CHECK(dav2NetworkSize(518, 518, 518) == std::pair<int64_t, int64_t>{518, 518});
  CHECK(dav2NetworkSize(60, 80, 70) == std::pair<int64_t, int64_t>{70, 98});
  CHECK(dav2NetworkSize(375, 1242, 518) == std::pair<int64_t, int64_t>{518, 1722});
}

TEST_CASE("preprocessing equals the reference's bit for bit") {
  for (const char* file : {"dav2-tiny_56x84", "dav2-vits_60x80"}) {
    CAPTURE(file);
    WeightStore g(std::string(COGSTEREO_TEST_DATA) + "/" + file + ".safetensors");
    const HostTensor x = dav2Preprocess(goldenImage(g), std::stoll(g.metadataValue("input_size")));
    const WeightInfo* ref = g.find("input.dav2");
    REQUIRE(ref != nullptr);
    CHECK(std::vector<int64_t>{x.shape.n, x.shape.c, x.shape.h, x.shape.w} == ref->shape);
    const std::vector<float> expected = g.floats(ref->name, ref->shape);
    CHECK(std::memcmp(x.data.data(), expected.data(), expected.size() * 4) == 0);
  }
  Image8 tiny{10, 10, std::vector<unsigned char>(300, 7)};
  CHECK_THROWS_WITH(dav2Preprocess(tiny, 500), doctest::Contains("input size 500 must be a positive multiple of 14"));
}

TEST_CASE("the positional table matches PyTorch's fp32 bicubic to 1e-5") {
  WeightStore g(std::string(COGSTEREO_TEST_DATA) + "/dav2-vits_60x80.safetensors");
  const uint64_t seed = std::stoull(g.metadataValue("seed"));
  const std::vector<float> table = seededTensor(seed, "pretrained.pos_embed", {1, 1370, 384});
  const std::vector<float> ours = dav2PositionTable(table, 37, 384, 5, 7);
  const WeightInfo* ref = g.find("stage.pos_embed");
  REQUIRE(ref != nullptr);
  const std::vector<float> expected = g.floats(ref->name, ref->shape);
  REQUIRE(ours.size() == expected.size());
  double maxDiff = 0;
  for (size_t i = 0; i < ours.size(); ++i) maxDiff = std::max(maxDiff, double(std::fabs(ours[i] - expected[i])));
  CHECK(maxDiff < 1e-5);
  CHECK(dav2PositionTable(table, 37, 384, 37, 37) == table);
}
