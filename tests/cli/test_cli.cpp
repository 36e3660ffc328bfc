// The cogstereo command line, run as a user would: outputs read back, errors checked by message.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cogstereo/dav2.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/io.hpp"
#include "cogstereo/runner.hpp"
#include "cli_util.hpp"
#include "test_util.hpp"

using namespace testutil;
using namespace clitest;

TEST_CASE("cogstereo mono writes the depth map as PFM and PNG at the image size") {
  const std::string image = writePpm(50, 40), weights = tinyWeights();
  const std::string pfm = tmp("depth.pfm").string(), png = tmp("depth.png").string();
  const Run r = cli("mono --image '" + image + "' --weights '" + weights + "' --out '" + pfm + "' --png '" + png +
                    "' --input-size 56");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const HostTensor depth = readPfm(pfm);
  CHECK(depth.shape == Shape{1, 1, 40, 50});
  // The same model in-process gives the same map.
  DepthAnythingV2 model(context(), weights, 40, 50, 56);
  CHECK(sameBits(depth, model.run(readImage8(image))));
  CHECK(fs::file_size(png) > 100);
  for (const auto& p : {image, weights, pfm, png}) fs::remove(p);
}

TEST_CASE("cogstereo mono errors name the problem") {
  const std::string image = writePpm(30, 20), weights = tinyWeights(), out = tmp("o.pfm").string();
  Run r = cli("mono --image /no/such.png --weights '" + weights + "' --out '" + out + "'");
  CHECK(r.code == 1);
  CHECK(r.err.find("cannot read image '/no/such.png': no such file") != std::string::npos);
  r = cli("mono --image '" + image + "' --weights '" + weights + "' --out '" + out + "' --input-size 50");
  CHECK(r.code == 2);
  CHECK(r.err.find("--input-size must be a multiple of 14 (the patch size), got 50") != std::string::npos);
  r = cli("mono --image '" + image + "' --weights '" + image + "' --out '" + out + "'");
  CHECK(r.code == 1);
  CHECK(r.err.find("weights '" + image + "'") != std::string::npos);
  r = cli("mono --image '" + image + "' --out '" + out + "'");
  CHECK(r.code == 2);
  CHECK(r.err.find("missing --weights") != std::string::npos);
  r = cli("mono --image '" + image + "' --weights '" + weights + "' --out '" + out + "' --device no-such-gpu");
  CHECK(r.code == 1);
  CHECK(r.err.find("no device matches 'no-such-gpu'") != std::string::npos);
  r = cli("mono --bogus 1");
  CHECK(r.code == 2);
  CHECK(r.err.find("unknown option '--bogus' for 'mono'") != std::string::npos);
  r = cli("frobnicate");
  CHECK(r.code == 2);
  CHECK(r.err.find("unknown command 'frobnicate'") != std::string::npos);
  for (const auto& p : {image, weights}) fs::remove(p);
}

TEST_CASE("cogstereo stereo writes the disparity as PFM and PNG at the image size") {
  const std::string left = writePpm(70, 48, "left.ppm"), right = writePpm(70, 48, "right.ppm");
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  const std::string pfm = tmp("disp.pfm").string(), png = tmp("disp.png").string();
  const Run r = cli("stereo --left '" + left + "' --right '" + right + "' --weights '" + weights + "' --out '" + pfm +
                    "' --png '" + png + "' --iters 2");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const HostTensor disp = readPfm(pfm);
  CHECK(disp.shape == Shape{1, 1, 48, 70});
  IgevStereo model(context(), weights, 48, 70, 2);
  CHECK(sameBits(disp, model.run(readImage8(left), readImage8(right))));
  CHECK(fs::file_size(png) > 100);
  for (const auto& p : {left, right, weights, pfm, png}) fs::remove(p);
}

TEST_CASE("cogstereo stereo --model raft-stereo and selective-igev run those networks' weights") {
  const std::string left = writePpm(70, 48, "left.ppm"), right = writePpm(70, 48, "right.ppm");
  const std::string pfm = tmp("disp.pfm").string();
  for (const auto& [golden, family, model] :
       {std::tuple{"raft-stereo-tiny_64x96", "raft-stereo", "raft-stereo-tiny"},
        std::tuple{"selective-igev-tiny_64x96", "selective-igev", "selective-igev-tiny"}}) {
    CAPTURE(family);
    const std::string weights = tinyWeights(golden, family);
    const std::string common = "stereo --left '" + left + "' --right '" + right + "' --weights '" + weights +
                               "' --out '" + pfm + "' --iters 2";
    const Run r = cli(common + " --model " + family);
    REQUIRE_MESSAGE(r.code == 0, r.err);
    const StereoResult expected =
        StereoRunner(context(), weights, {.iterations = 2}).run(readImage8(left), readImage8(right));
    CHECK(sameBits(readPfm(pfm), expected.disparity));
    const Run wrong = cli(common + " --model igev");
    CHECK(wrong.code == 1);
    CHECK(wrong.err.find("--model igev, but weights '" + weights + "' hold the " + family + " model '" + model + "'") !=
          std::string::npos);
    fs::remove(weights);
  }
  for (const auto& p : {left, right, pfm}) fs::remove(p);
}

TEST_CASE(
    "cogstereo stereo --precision fp16 --fp16-arithmetic on runs the convolutions in fp16, where the device can") {
  const std::string left = writePpm(70, 48, "left.ppm"), right = writePpm(70, 48, "right.ppm");
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev"), pfm = tmp("disp.pfm").string();
  const std::string common =
      "stereo --left '" + left + "' --right '" + right + "' --weights '" + weights + "' --out '" + pfm + "' --iters 2";
  const Run r = cli(common + " --precision fp16 --fp16-arithmetic on");
  if (context().device().shaderFloat16) {
    REQUIRE_MESSAGE(r.code == 0, r.err);
    const RunnerOptions half{.iterations = 2, .precision = Precision::FP16, .fp16Arithmetic = true};
    CHECK(sameBits(readPfm(pfm),
                   StereoRunner(context(), weights, half).run(readImage8(left), readImage8(right)).disparity));
  } else {  // SwiftShader
    CHECK(r.code == 1);
    CHECK(r.err.find("fp16 arithmetic needs the shaderFloat16 feature") != std::string::npos);
  }
  Run wrong = cli(common + " --fp16-arithmetic on");
  CHECK(wrong.code == 2);
  CHECK(wrong.err.find("--fp16-arithmetic applies to --precision fp16") != std::string::npos);
  wrong = cli(common + " --precision fp16 --fp16-arithmetic yes");
  CHECK(wrong.code == 2);
  CHECK(wrong.err.find("--fp16-arithmetic must be on or off, got 'yes'") != std::string::npos);
  for (const auto& p : {left, right, weights, pfm}) fs::remove(p);
}

TEST_CASE("cogstereo stereo errors name the problem") {
  const std::string left = writePpm(64, 48, "left.ppm"), right = writePpm(60, 48, "right.ppm");
  const std::string small = writePpm(30, 20, "small.ppm");
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev"), dav2 = tinyWeights(), out = tmp("d.pfm").string();
  auto run = [&](const std::string& l, const std::string& r, const std::string& w, const std::string& extra = "") {
    return cli("stereo --left '" + l + "' --right '" + r + "' --weights '" + w + "' --out '" + out + "' " + extra);
  };
  Run r = run(left, right, weights);
  CHECK(r.code == 1);
  CHECK(r.err.find("left image is 64x48 but right image is 60x48; a stereo pair must have one size") !=
        std::string::npos);
  r = run(left, "/no/such.png", weights);
  CHECK(r.code == 1);
  CHECK(r.err.find("cannot read image '/no/such.png'") != std::string::npos);
  r = run(left, left, dav2);
  CHECK(r.code == 1);
  CHECK(r.err.find("hold a dav2 model, not a stereo network (cogstereo, igev, raft-stereo or selective-igev)") !=
        std::string::npos);
  r = run(left, left, dav2, "--model igev");
  CHECK(r.code == 1);
  CHECK(r.err.find("hold a dav2 model, not a stereo network") != std::string::npos);
  r = run(small, small, weights);
  CHECK(r.code == 1);
  CHECK(r.err.find("image 30x20 is too small for IGEV") != std::string::npos);
  r = run(left, left, weights, "--iters 0");
  CHECK(r.code == 2);
  CHECK(r.err.find("--iters") != std::string::npos);
  r = run(left, left, weights, "--model cogstereo");
  CHECK(r.code == 1);
  CHECK(r.err.find("--model cogstereo, but weights '" + weights + "' hold the igev model 'igev-tiny'") !=
        std::string::npos);
  r = run(left, left, weights, "--model psmnet");
  CHECK(r.code == 2);
  CHECK(r.err.find("--model must be cogstereo, igev, raft-stereo, selective-igev or sgbm, got 'psmnet'") !=
        std::string::npos);
  for (const auto& p : {left, right, small, weights, dav2}) fs::remove(p);
}

TEST_CASE("cogstereo devices lists every device and names the one commands open") {
  const Run r = cli("devices");
  CHECK(r.code == 0);
  CHECK(r.out.find("0: ") == 0);
  const DeviceInfo& opened = context().device();
  CAPTURE(r.out);
  CHECK(r.out.find("commands open " + std::to_string(opened.index) + ": " + opened.name + " (") != std::string::npos);
}

TEST_CASE("every command answers --help") {
  for (const char* c : {"devices", "mono", "stereo", "eval", "demo", "graph-demo"}) {
    CAPTURE(c);
    const Run r = cli(std::string(c) + " --help");
    CHECK(r.code == 0);
    CHECK(r.out.find(std::string("usage: cogstereo ") + c) == 0);
    CHECK(r.out.find("  --help") != std::string::npos);
  }
  const Run top = cli("--help");
  CHECK(top.code == 0);
  CHECK(top.out.find("  eval ") != std::string::npos);
}
