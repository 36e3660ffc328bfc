// IGEV-Stereo on the device against the PyTorch reference's goldens, stage by stage: features,
// volumes, the initial disparity, every iteration's disparity and the upsampled output.
#include <doctest/doctest.h>

#include "cogstereo/igev.hpp"
#include "golden_util.hpp"

using namespace testutil;

namespace {

void runGolden(const std::string& name) {
  const Golden golden = loadGolden(name, "igev");
  const WeightStore& ref = golden.store;
  const WeightStore weights(golden.weightsPath);
  const IgevConfig cfg = IgevConfig::fromWeights(weights);
  const int iters = std::stoi(ref.metadataValue("iters"));
  const HostTensor left = goldenImage(ref, "input.left"), right = goldenImage(ref, "input.right");
  const Graph g = buildIgevGraph(weights, cfg, left.shape.h, left.shape.w, {.iterations = iters, .stages = true});
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"left", igevNormalize(left)}, {"right", igevNormalize(right)}});

  auto image = [&](const std::string& stageName, double tol) {
    return checkStage(stageName, out.at(stageName), goldenImage(ref, "stage." + stageName), tol);
  };
  auto volume = [&](const std::string& stageName, double tol) {
    const HostTensor r = stage(ref, "stage." + stageName, volumeShape(ref.find("stage." + stageName)->shape));
    checkStage(stageName, out.at(stageName), r, tol);
  };
  // The feature nets' instance norms scale up the rounding of the convs before them (planes
  // of small spread, seeded weights): measured up to 9e-6 of the range with Winograd, 5e-6
  // without, so these stages get 3e-5; the later ones stay at 1e-5.
  for (const char* side : {"left", "right"}) {
    for (int i = 0; i < 4; ++i) image(std::string("features_") + side + "." + std::to_string(i), 3e-5);
    image(std::string("stem_2_") + side, 3e-5);
    image(std::string("stem_4_") + side, 3e-5);
    image(std::string("match_") + side, 3e-5);
  }
  volume("gwc_volume", 1e-5);
  volume("gwc_attended", 1e-5);
  volume("geo_volume", 1e-5);
  {  // the classifier's one-channel volume is the reference's squeezed logits, same order
    const HostTensor logits = out.at("cost_logits");
    checkStage("cost_logits", logits, HostTensor(logits.shape, goldenImage(ref, "stage.cost_logits").data), 1e-5);
  }
  image("init_disp", 1e-5);
  for (int l = 0; l < 3; ++l) {
    image("net." + std::to_string(l), 1e-5);
    image("inp." + std::to_string(l), 1e-5);
    for (int k = 0; k < 3; ++k) {
      const std::string n = "context." + std::to_string(l) + "." + std::to_string(k);
      checkStage(n, channelSlice(out.at("context." + std::to_string(l)), k * cfg.hiddenDim, cfg.hiddenDim),
                 goldenImage(ref, "stage." + n), 1e-5);
    }
  }
  checkStage("all_pairs_corr", correlationAsReference(out.at("all_pairs_corr")),
             stage(ref, "stage.all_pairs_corr", imageShape(ref.find("stage.all_pairs_corr")->shape)), 1e-5);
  image("geo_feat_0", 1e-5);
  for (int k = 0; k < iters; ++k) image("disp_iter_" + std::to_string(k), 1e-4);
  image("mask_feat", 1e-4);
  const HostTensor up = goldenImage(ref, "stage.disp_up");
  image("disp_up", 1e-4);
  // The product's promise: the final disparity within 1e-3 px of the reference in fp32.
  const Comparison final = compare(out.at("disparity"), up, {1e-3, 0.0});
  MESSAGE("disparity: max abs " << final.maxAbs << " px");
  CHECK_MESSAGE(final.violations == 0, final.str());
}

}  // namespace

TEST_CASE("the IGEV key list derived from the builder is exactly the reference's state_dict") {
  for (const char* name : {"igev-tiny_64x96", "igev_64x96"}) {
    CAPTURE(name);
    const Golden golden = loadGolden(name, "igev");
    const WeightStore weights(golden.weightsPath);
    const IgevConfig cfg = IgevConfig::fromWeights(weights);
    const auto expected = cfg.expectedWeights();
    CHECK(expected.size() == weights.tensors().size());
    CHECK(weights.validate(expected).empty());
    // The built-in config is the one weights/convert.py writes for this model.
    CHECK(IgevConfig::builtin(cfg.name).toJson() == golden.store.metadataValue("config"));
  }
  CHECK_THROWS_WITH(IgevConfig::builtin("igev-huge"),
                    "unknown IGEV model 'igev-huge'; known: igev, igev-tiny, selective-igev, selective-igev-tiny");
}

TEST_CASE("IGEV tiny matches the reference stage by stage") { runGolden("igev-tiny_64x96"); }
TEST_CASE("IGEV (the sceneflow configuration) matches the reference stage by stage") { runGolden("igev_64x96"); }

TEST_CASE("IGEV rejects other models' weights, mismatched pairs and images too small") {
  const Golden golden = loadGolden("igev-tiny_64x96", "igev");
  const std::string other = golden.weightsPath + ".dav2";
  writeSafetensors(other, {{"x", {1}, {0.0f}}}, {{"family", "dav2"}, {"model", "dav2-vits"}, {"config", "{}"}});
  CHECK_THROWS_WITH(IgevStereo(context(), other, 64, 96, 1),
                    doctest::Contains("hold model 'dav2-vits', expected an IGEV-Stereo model"));
  std::filesystem::remove(other);
  CHECK_THROWS_WITH(IgevStereo(context(), golden.weightsPath, 24, 96, 1),
                    doctest::Contains("image 96x24 is too small for IGEV: both sides must be at least 32 pixels"));
  CHECK_THROWS_WITH(IgevStereo(context(), golden.weightsPath, 64, 96, 0),
                    doctest::Contains("iterations must be at least 1, got 0"));
  IgevStereo model(context(), golden.weightsPath, 64, 96, 1);
  const Image8 a{64, 96, std::vector<unsigned char>(64 * 96 * 3, 100)};
  const Image8 b{64, 80, std::vector<unsigned char>(64 * 80 * 3, 100)};
  CHECK_THROWS_WITH(model.run(a, b), doctest::Contains("left image is 96x64 but right image is 80x64"));
  CHECK_THROWS_WITH(model.run(b, b), doctest::Contains("left image is 80x64 but the model was built for 96x64"));
}

TEST_CASE("IGEV pads sizes that are not multiples of 32, crops back, and reports each iteration") {
  const Golden golden = loadGolden("igev-tiny_64x96", "igev");
  IgevStereo model(context(), golden.weightsPath, 50, 70, 2);
  Image8 img{50, 70, std::vector<unsigned char>(50 * 70 * 3)};
  for (size_t i = 0; i < img.bgr.size(); ++i) img.bgr[i] = static_cast<unsigned char>((i * 37) % 251);
  std::vector<int> seen;
  const HostTensor d = model.run(img, img, [&](int done, int total) {
    CHECK(total == 2);
    seen.push_back(done);
  });
  CHECK(d.shape == Shape{1, 1, 50, 70});
  CHECK(seen == std::vector<int>{1, 2});
  CHECK(allFinite(d));
}
