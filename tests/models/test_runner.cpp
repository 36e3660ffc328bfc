// The high-level runners: the model a weights file holds, compiled once per image size, giving
// the bits the per-size models give, and clear errors for what they cannot run.
#include <doctest/doctest.h>

#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/dav2.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/raft_stereo.hpp"
#include "cogstereo/runner.hpp"
#include "cli_util.hpp"
#include "test_util.hpp"

using namespace testutil;
using namespace clitest;

namespace {

Image8 patternImage(int w, int h, int shift) {
  Image8 image{h, w, std::vector<unsigned char>(static_cast<size_t>(w) * h * 3)};
  for (size_t i = 0; i < image.bgr.size(); ++i) image.bgr[i] = static_cast<unsigned char>((i * 37 + shift * 11) % 251);
  return image;
}

RunnerOptions twoIterations() {
  RunnerOptions options;
  options.iterations = 2;
  return options;
}

}  // namespace

TEST_CASE("StereoRunner runs IGEV at any size, reusing and evicting compiled sizes") {
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  StereoRunner runner(context(), weights, twoIterations());
  CHECK(runner.family() == "igev");
  CHECK(runner.name() == "igev-tiny");
  CHECK_FALSE(runner.hasUncertainty());
  CHECK(runner.compiledSizes() == 0);

  const Image8 l1 = patternImage(70, 48, 0), r1 = patternImage(70, 48, 3);
  const StereoResult a = runner.run(l1, r1);
  CHECK(a.disparity.shape == Shape{1, 1, 48, 70});
  CHECK_FALSE(a.uncertainty);
  IgevStereo direct(context(), weights, 48, 70, 2);
  CHECK(sameBits(a.disparity, direct.run(l1, r1)));

  const Image8 l2 = patternImage(64, 40, 1), r2 = patternImage(64, 40, 5);
  CHECK(runner.run(l2, r2).disparity.shape == Shape{1, 1, 40, 64});
  CHECK(runner.compiledSizes() == 2);
  CHECK(sameBits(runner.run(l1, r1).disparity, a.disparity));  // the kept 70x48 model, run again
  CHECK(runner.compiledSizes() == 2);
  runner.prepare(32, 32);  // a third size evicts the least recently used (64x40)
  CHECK(runner.compiledSizes() == 2);
  CHECK(sameBits(runner.run(l1, r1).disparity, a.disparity));
  fs::remove(weights);
}

// On each base, at a size every base pads: the uncertainty is cropped as the disparity is.
TEST_CASE("StereoRunner runs CogStereo on every base and returns its uncertainty") {
  for (const char* golden :
       {"cogstereo-tiny_64x96", "cogstereo-selective-tiny_64x96", "cogstereo-raft-realtime-tiny_64x96"}) {
    CAPTURE(golden);
    const std::string weights = tinyWeights(golden, "cogstereo");
    RunnerOptions options = twoIterations();
    options.dav2InputSize = 56;
    StereoRunner runner(context(), weights, options);
    CHECK(runner.family() == "cogstereo");
    CHECK(runner.hasUncertainty());
    const Image8 left = patternImage(70, 48, 0), right = patternImage(70, 48, 2);
    const StereoResult r = runner.run(left, right);
    REQUIRE(r.uncertainty);
    CHECK(r.uncertainty->shape == Shape{1, 1, 48, 70});
    CHECK(allFinite(*r.uncertainty));
    CogStereo direct(context(), weights, 48, 70, 2, 56);
    const CogStereo::Result expected = direct.run(left, right);
    CHECK(sameBits(r.disparity, expected.disparity));
    CHECK(sameBits(*r.uncertainty, expected.uncertainty));
    fs::remove(weights);
  }
}

TEST_CASE("StereoRunner runs RAFT-Stereo at a size it pads, with each iteration's progress") {
  const std::string weights = tinyWeights("raft-stereo-realtime-tiny_64x96", "raft-stereo");
  StereoRunner runner(context(), weights, twoIterations());
  CHECK(runner.family() == "raft-stereo");
  CHECK(runner.name() == "raft-stereo-realtime-tiny");
  CHECK_FALSE(runner.hasUncertainty());
  const Image8 left = patternImage(70, 48, 0), right = patternImage(70, 48, 4);
  std::vector<int> seen;
  const StereoResult r = runner.run(left, right, [&](int done, int total) {
    CHECK(total == 2);
    seen.push_back(done);
  });
  CHECK(r.disparity.shape == Shape{1, 1, 48, 70});
  CHECK(seen == std::vector<int>{1, 2});
  CHECK(allFinite(r.disparity));
  CHECK_FALSE(r.uncertainty);
  RaftStereo direct(context(), weights, 48, 70, 2);
  CHECK(sameBits(r.disparity, direct.run(left, right)));
  CHECK_THROWS_WITH(RaftStereo(context(), weights, 24, 70, 2),
                    doctest::Contains("image 70x24 is too small for RAFT-Stereo: both sides must be at least 32"));
  fs::remove(weights);
}

TEST_CASE("StereoRunner runs Selective-IGEV through IGEV's model") {
  const std::string weights = tinyWeights("selective-igev-tiny_64x96", "selective-igev");
  StereoRunner runner(context(), weights, twoIterations());
  CHECK(runner.family() == "selective-igev");
  CHECK(runner.name() == "selective-igev-tiny");
  CHECK_FALSE(runner.hasUncertainty());
  const Image8 left = patternImage(70, 48, 0), right = patternImage(70, 48, 6);
  const StereoResult r = runner.run(left, right);
  IgevStereo direct(context(), weights, 48, 70, 2);
  CHECK(direct.config().selective);
  CHECK(sameBits(r.disparity, direct.run(left, right)));
  fs::remove(weights);
}

TEST_CASE("MonoRunner gives DepthAnythingV2's depth at the image size") {
  const std::string weights = tinyWeights();
  RunnerOptions options;
  options.dav2InputSize = 56;
  MonoRunner runner(context(), weights, options);
  CHECK(runner.name() == "dav2-tiny");
  const Image8 image = patternImage(50, 40, 4);
  DepthAnythingV2 direct(context(), weights, 40, 50, 56);
  CHECK(sameBits(runner.run(image), direct.run(image)));
  CHECK(runner.compiledSizes() == 1);
  fs::remove(weights);
}

TEST_CASE("the runners' errors name the value and what was expected") {
  const std::string igev = tinyWeights("igev-tiny_64x96", "igev"), dav2 = tinyWeights();
  CHECK_THROWS_WITH(StereoRunner(context(), dav2), doctest::Contains("hold a dav2 model, not a stereo network"));
  CHECK_THROWS_WITH(MonoRunner(context(), igev), doctest::Contains("expected a Depth-Anything-V2 model"));
  CHECK_THROWS_WITH(StereoRunner(context(), "/no/such.safetensors"), doctest::Contains("/no/such.safetensors"));
  RunnerOptions bad;
  bad.iterations = 0;
  CHECK_THROWS_WITH(StereoRunner(context(), igev, bad), "runner option iterations is 0; expected 1 to 1000");
  bad = {};
  bad.dav2InputSize = 50;
  CHECK_THROWS_WITH(MonoRunner(context(), dav2, bad),
                    "runner option dav2InputSize is 50; expected a positive multiple of 14 (the patch size)");
  bad = {};
  bad.maxCompiledSizes = 0;
  CHECK_THROWS_WITH(StereoRunner(context(), igev, bad), "runner option maxCompiledSizes is 0; expected at least 1");
  bad = {};
  bad.context.device = "no-such-gpu";
  CHECK_THROWS_WITH(StereoRunner(igev, bad), doctest::Contains("no device matches 'no-such-gpu'"));

  StereoRunner runner(context(), igev, twoIterations());
  CHECK_THROWS_WITH(runner.run(patternImage(64, 48, 0), patternImage(60, 48, 0)),
                    "left image is 64x48 but right image is 60x48; a stereo pair must have one size");
  CHECK_THROWS_WITH(runner.run(Image8{}, Image8{}), "left image is 0x0; expected a positive size");
  Image8 torn = patternImage(64, 48, 0);
  torn.bgr.resize(10);
  CHECK_THROWS_WITH(runner.run(patternImage(64, 48, 0), torn),
                    "right image holds 10 bytes; a 64x48 image has 9216 (3 per pixel)");
  CHECK(runner.compiledSizes() == 0);  // nothing compiled for a refused pair
  MonoRunner mono(context(), dav2);
  CHECK_THROWS_WITH(mono.run(Image8{}), "the image is 0x0; expected a positive size");
  fs::remove(igev);
  fs::remove(dav2);
}

TEST_CASE("RGB rows convert to Image8 and back, whatever their stride") {
  const int w = 3, h = 2;
  const size_t stride = 11;  // 9 bytes of pixels and 2 of padding per row
  std::vector<unsigned char> rgb(stride * h, 0xee);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w * 3; ++x) rgb[y * stride + x] = static_cast<unsigned char>(10 * y + x);
  const Image8 image = image8FromRgb(rgb.data(), h, w, stride);
  CHECK(image.bgr[0] == 2);  // blue is the third RGB byte
  CHECK(image.bgr[2] == 0);
  CHECK(image.bgr[9] == 12);  // row 1 starts at 10
  const std::vector<unsigned char> back = rgbBytes(image);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w * 3; ++x) CHECK(back[static_cast<size_t>(y) * w * 3 + x] == rgb[y * stride + x]);
  CHECK_THROWS_WITH(image8FromRgb(rgb.data(), h, w, 8),
                    "RGB image of 3x2 with rows 8 bytes apart; expected a positive size and rows of 3 bytes a pixel");
}
