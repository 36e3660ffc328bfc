// Selective-IGEV on the device against the PyTorch reference's goldens: IGEV's front end (its
// stages where the golden holds them), the attended context and spatial attention per level,
// every iteration's disparity through the Selective Recurrent Units, the mask features and the
// upsampled output; and its key list against the public checkpoint's.
#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>

#include "cogstereo/igev.hpp"
#include "golden_util.hpp"

using namespace testutil;

namespace {

void runGolden(const std::string& name) {
  const Golden golden = loadGolden(name, "selective-igev");
  const WeightStore& ref = golden.store;
  const WeightStore weights(golden.weightsPath);
  const IgevConfig cfg = IgevConfig::fromWeights(weights);
  REQUIRE(cfg.selective);
  const int iters = std::stoi(ref.metadataValue("iters"));
  const HostTensor left = goldenImage(ref, "input.left"), right = goldenImage(ref, "input.right");
  const Graph g = buildIgevGraph(weights, cfg, left.shape.h, left.shape.w, {.iterations = iters, .stages = true});
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"left", igevNormalize(left)}, {"right", igevNormalize(right)}});

  auto image = [&](const std::string& stageName, double tol) {
    if (!ref.find("stage." + stageName)) return;  // the full configuration's golden leaves IGEV's front end out
    checkStage(stageName, out.at(stageName), goldenImage(ref, "stage." + stageName), tol);
  };
  // The feature nets' instance norms scale up the convs' rounding, as in IGEV's test.
  image("features_left.0", 3e-5);
  image("match_left", 3e-5);
  checkStage("geo_volume", out.at("geo_volume"),
             stage(ref, "stage.geo_volume", volumeShape(ref.find("stage.geo_volume")->shape)), 1e-5);
  image("init_disp", 1e-5);
  for (int l = 0; l < 3; ++l) {
    const std::string level = std::to_string(l);
    image("net." + level, 3e-5);  // SwiftShader's tanh: 1.2e-5 of the range at 1/8 of the full golden
    image("inp." + level, 1e-5);
    image("context." + level + ".0", 1e-5);  // inp * cam(inp)
    image("context." + level + ".1", 1e-5);  // sam's attention
  }
  image("geo_feat_0", 1e-5);
  for (int k = 0; k < iters; ++k) image("disp_iter_" + std::to_string(k), 1e-4);
  image("mask_feat", 1e-4);
  image("disp_up", 1e-4);
  const Comparison final = compare(out.at("disparity"), goldenImage(ref, "stage.disp_up"), {1e-3, 0.0});
  MESSAGE("disparity: max abs " << final.maxAbs << " px");
  CHECK_MESSAGE(final.violations == 0, final.str());
}

}  // namespace

TEST_CASE("the Selective-IGEV key list derived from the builder is the public checkpoint's") {
  std::ifstream in(std::string(COGSTEREO_TEST_DATA) + "/../../weights/keys/selective_igev.txt");
  REQUIRE(in.good());
  std::vector<std::pair<std::string, std::string>> published;  // name, shape as "AxBxC"
  std::string name, shape, dtype;
  while (in >> name >> shape >> dtype)
    if (name.find("num_batches_tracked") == std::string::npos) published.push_back({name.substr(7), shape});
  std::vector<std::pair<std::string, std::string>> derived;
  for (const ExpectedWeight& k : IgevConfig::builtin("selective-igev").expectedWeights()) {
    std::string dims;
    for (int64_t d : k.shape) dims += (dims.empty() ? "" : "x") + std::to_string(d);
    derived.push_back({k.name, dims});
  }
  std::sort(published.begin(), published.end());
  std::sort(derived.begin(), derived.end());
  CHECK(published.size() == 785 - 109);  // the checkpoint's keys less its BatchNorm counters
  CHECK(derived == published);
  for (const char* golden : {"selective-igev-tiny_64x96", "selective-igev_64x96"}) {
    CAPTURE(golden);
    const Golden g = loadGolden(golden, "selective-igev");
    const WeightStore weights(g.weightsPath);
    const IgevConfig cfg = IgevConfig::fromWeights(weights);
    CHECK(weights.validate(cfg.expectedWeights()).empty());
    CHECK(cfg.expectedWeights().size() == weights.tensors().size());
    CHECK(IgevConfig::builtin(cfg.name).toJson() == g.store.metadataValue("config"));
  }
}

TEST_CASE("Selective-IGEV tiny matches the reference stage by stage") { runGolden("selective-igev-tiny_64x96"); }
TEST_CASE("Selective-IGEV (its checkpoint's configuration) matches the reference stage by stage") {
  runGolden("selective-igev_64x96");
}
