// The cogstereo command line, run as a user would: outputs read back, errors checked by message.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cogstereo/dav2.hpp"
#include "cogstereo/io.hpp"
#include "test_util.hpp"
#include "weights/json.hpp"

using namespace testutil;
namespace fs = std::filesystem;

namespace {

fs::path tmp(const std::string& name) { return fs::temp_directory_path() / ("cogstereo_cli_" + std::to_string(::getpid()) + "_" + name); }

struct Run {
  int code;
  std::string err;
};

Run cli(const std::string& args) {
  const fs::path err = tmp("stderr");
  const std::string cmd = "'" COGSTEREO_CLI_PATH "' " + args + " > /dev/null 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  std::ifstream f(err);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return {WEXITSTATUS(status), text};
}

// A binary PPM (P6) test image: gradients, so depth is not constant.
std::string writePpm(int w, int h) {
  const fs::path p = tmp("image.ppm");
  std::ofstream f(p, std::ios::binary);
  f << "P6\n" << w << " " << h << "\n255\n";
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) f.put(static_cast<char>(x * 4)).put(static_cast<char>(y * 4)).put(static_cast<char>((x * y) & 255));
  return p.string();
}

std::string tinyWeights() {
  WeightStore g(std::string(COGSTEREO_TEST_DATA) + "/dav2-tiny_56x84.safetensors");
  std::vector<ExpectedWeight> keys;
  for (const auto& e : cogstereo::json::parse(g.metadataValue("weight_keys")).array) {
    ExpectedWeight k{e.array.at(0).string, {}};
    for (const auto& d : e.array.at(1).array) k.shape.push_back(d.integer);
    keys.push_back(k);
  }
  const std::string path = tmp("dav2-tiny.safetensors").string();
  writeSeededWeights(path, 13, keys, {{"family", "dav2"}, {"model", "dav2-tiny"}, {"config", g.metadataValue("config")}});
  return path;
}

}  // namespace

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

TEST_CASE("every command answers --help") {
  for (const char* c : {"devices", "mono", "graph-demo"}) {
    CAPTURE(c);
    CHECK(cli(std::string(c) + " --help").code == 0);
  }
  CHECK(cli("--help").code == 0);
}
