// Depth-Anything-V2 on the device against the PyTorch reference's goldens, stage by stage.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>

#include "cogstereo/dav2.hpp"
#include "ops/reference.hpp"
#include "golden_util.hpp"

using namespace testutil;
namespace fs = std::filesystem;

namespace {

void runGolden(const std::string& name) {
  Golden golden = loadGolden(name, "dav2");
  const WeightStore weights(golden.weightsPath);
  const Dav2Config cfg = Dav2Config::fromWeights(weights);
  const WeightInfo* in = golden.store.find("input.dav2");
  const WeightInfo* raw = golden.store.find("input.image_bgr");
  REQUIRE((in && raw));
  const Shape inShape{in->shape[0], in->shape[1], in->shape[2], in->shape[3]};
  const Graph g = buildDav2Graph(weights, cfg, inShape.h, inShape.w, raw->shape[0], raw->shape[1], true);
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"image", stage(golden.store, "input.dav2", inShape)}});
  const int64_t gh = inShape.h / 14, gw = inShape.w / 14;
  for (int64_t tap : cfg.tappedBlocks) {
    const std::string t = "tokens_" + std::to_string(tap);
    checkStage(t, out.at(t), stage(golden.store, "stage." + t, {1, cfg.embedDim, gh, gw}), 1e-5);
  }
  for (int n = 4; n >= 1; --n) {
    const std::string p = "dpt_path_" + std::to_string(n);
    checkStage(p, out.at(p), stage(golden.store, "stage." + p, out.at(p).shape), 1e-5);
  }
  checkStage("depth_network", out.at("depth_network"),
             stage(golden.store, "stage.depth", out.at("depth_network").shape), 1e-4);
  checkStage("depth", out.at("depth"), stage(golden.store, "stage.depth_resized", out.at("depth").shape), 1e-4);
}

}  // namespace

TEST_CASE("the expected DAv2 weights are exactly the reference's state_dict") {
  for (const char* name : {"dav2-tiny_56x84", "dav2-vits_60x80"}) {
    CAPTURE(name);
    Golden golden = loadGolden(name, "dav2");
    const WeightStore weights(golden.weightsPath);
    const auto expected = Dav2Config::fromWeights(weights).expectedWeights();
    CHECK(expected.size() == weights.tensors().size());
    CHECK(weights.validate(expected).empty());
  }
}

TEST_CASE("DAv2 tiny matches the reference stage by stage") { runGolden("dav2-tiny_56x84"); }
TEST_CASE("DAv2 ViT-S matches the reference stage by stage") { runGolden("dav2-vits_60x80"); }

TEST_CASE("DAv2 rejects weights of another model and bad input sizes") {
  Golden golden = loadGolden("dav2-tiny_56x84", "dav2");
  const std::string igev = golden.weightsPath + ".igev";
  writeSafetensors(igev, {{"x", {1}, {0.0f}}}, {{"family", "igev"}, {"model", "igev"}, {"config", "{}"}});
  CHECK_THROWS_WITH(DepthAnythingV2(context(), igev, 56, 84, 56),
                    doctest::Contains("hold model 'igev', expected a Depth-Anything-V2 model"));
  CHECK_THROWS_WITH(DepthAnythingV2(context(), golden.weightsPath, 56, 84, 50),
                    doctest::Contains("input size 50 must be a positive multiple of 14"));
  DepthAnythingV2 model(context(), golden.weightsPath, 56, 84, 56);
  Image8 wrong{40, 40, std::vector<unsigned char>(40 * 40 * 3)};
  CHECK_THROWS_WITH(model.run(wrong), doctest::Contains("image is 40x40 but the model was built for 84x56"));
  fs::remove(igev);
}
