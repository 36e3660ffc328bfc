// RAFT-Stereo on the device against the PyTorch reference's goldens, stage by stage: the
// matching features, the context, the correlation and its first lookup, every iteration's
// disparity, the convex-upsampling mask and the output.
#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "cogstereo/raft_stereo.hpp"
#include "golden_util.hpp"

using namespace testutil;

namespace {

void runGolden(const std::string& name) {
  const Golden golden = loadGolden(name, "raft-stereo");
  const WeightStore& ref = golden.store;
  const WeightStore weights(golden.weightsPath);
  const RaftStereoConfig cfg = RaftStereoConfig::fromWeights(weights);
  const int iters = std::stoi(ref.metadataValue("iters"));
  const HostTensor left = goldenImage(ref, "input.left"), right = goldenImage(ref, "input.right");
  const Graph g = buildRaftStereoGraph(weights, cfg, left.shape.h, left.shape.w, {.iterations = iters, .stages = true});
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"left", igevNormalize(left)}, {"right", igevNormalize(right)}});

  auto image = [&](const std::string& stageName, double tol) {
    return checkStage(stageName, out.at(stageName), goldenImage(ref, "stage." + stageName), tol);
  };
  // The feature net's instance norms scale up the rounding of the convs before them, as IGEV's.
  image("fmap_left", 3e-5);
  image("fmap_right", 3e-5);
  for (int l = 0; l < cfg.gruLevels; ++l) {
    image("net." + std::to_string(l), 1e-5);
    image("inp." + std::to_string(l), 1e-5);
    for (int k = 0; k < 3; ++k) {
      const std::string n = "context." + std::to_string(l) + "." + std::to_string(k);
      checkStage(n, channelSlice(out.at("context." + std::to_string(l)), k * cfg.hiddenDim, cfg.hiddenDim),
                 goldenImage(ref, "stage." + n), 1e-5);
    }
  }
  checkStage("all_pairs_corr", correlationAsReference(out.at("all_pairs_corr")),
             stage(ref, "stage.all_pairs_corr", imageShape(ref.find("stage.all_pairs_corr")->shape)), 3e-5);
  image("corr_0", 3e-5);
  for (int k = 0; k < iters; ++k) image("disp_iter_" + std::to_string(k), 1e-4);
  image("up_mask", 1e-4);
  image("disp_up", 1e-4);
  // The product's promise: the final disparity within 1e-3 px of the reference in fp32.
  const Comparison final = compare(out.at("disparity"), goldenImage(ref, "stage.disp_up"), {1e-3, 0.0});
  MESSAGE("disparity: max abs " << final.maxAbs << " px");
  CHECK_MESSAGE(final.violations == 0, final.str());
}

// weights/keys/<file>: "name shape dtype" per line, as upstream's checkpoint holds them; the
// converter strips `module.` and drops the BatchNorm counters.
std::vector<ExpectedWeight> publicKeys(const std::string& file) {
  std::ifstream in(std::string(COGSTEREO_TEST_DATA) + "/../../weights/keys/" + file);
  REQUIRE_MESSAGE(in.good(), file);
  std::vector<ExpectedWeight> keys;
  std::string name, shape, dtype;
  while (in >> name >> shape >> dtype) {
    if (name.find("num_batches_tracked") != std::string::npos) continue;
    ExpectedWeight k{name.substr(name.rfind("module.", 0) == 0 ? 7 : 0), {}};
    std::stringstream dims(shape);
    for (std::string d; std::getline(dims, d, 'x');) k.shape.push_back(std::stoll(d));
    keys.push_back(std::move(k));
  }
  return keys;
}

bool sameKeys(std::vector<ExpectedWeight> a, std::vector<ExpectedWeight> b) {
  auto byName = [](const ExpectedWeight& x, const ExpectedWeight& y) { return x.name < y.name; };
  std::sort(a.begin(), a.end(), byName);
  std::sort(b.begin(), b.end(), byName);
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].name != b[i].name || a[i].shape != b[i].shape) {
      MESSAGE("first difference: " << a[i].name << " against " << b[i].name);
      return false;
    }
  return true;
}

}  // namespace

TEST_CASE("the RAFT-Stereo key lists derived from the builder are the public checkpoints'") {
  CHECK(sameKeys(RaftStereoConfig::builtin("raft-stereo").expectedWeights(), publicKeys("raft_stereo_sceneflow.txt")));
  CHECK(sameKeys(RaftStereoConfig::builtin("raft-stereo-realtime").expectedWeights(),
                 publicKeys("raft_stereo_realtime.txt")));
}

TEST_CASE("the RAFT-Stereo key list derived from the builder is exactly the reference's state_dict") {
  for (const char* name : {"raft-stereo-tiny_64x96", "raft-stereo-realtime-tiny_64x96", "raft-stereo_64x96",
                           "raft-stereo-realtime_64x96"}) {
    CAPTURE(name);
    const Golden golden = loadGolden(name, "raft-stereo");
    const WeightStore weights(golden.weightsPath);
    const RaftStereoConfig cfg = RaftStereoConfig::fromWeights(weights);
    const auto expected = cfg.expectedWeights();
    CHECK(expected.size() == weights.tensors().size());
    CHECK(weights.validate(expected).empty());
    // The built-in config is the one weights/convert.py writes for this model.
    CHECK(RaftStereoConfig::builtin(cfg.name).toJson() == golden.store.metadataValue("config"));
  }
  CHECK_THROWS_WITH(RaftStereoConfig::builtin("raft-stereo-huge"), doctest::Contains("unknown RAFT-Stereo model"));
}

TEST_CASE("RAFT-Stereo tiny matches the reference stage by stage") { runGolden("raft-stereo-tiny_64x96"); }
TEST_CASE("RAFT-Stereo realtime tiny matches the reference stage by stage") {
  runGolden("raft-stereo-realtime-tiny_64x96");
}
TEST_CASE("RAFT-Stereo (the sceneflow configuration) matches the reference stage by stage") {
  runGolden("raft-stereo_64x96");
}
TEST_CASE("RAFT-Stereo realtime (its checkpoint's configuration) matches the reference stage by stage") {
  runGolden("raft-stereo-realtime_64x96");
}

TEST_CASE("RAFT-Stereo refuses other models' weights and images too small for its pyramid") {
  const Golden golden = loadGolden("raft-stereo-realtime_64x96", "raft-stereo");
  // 4 correlation levels at 1/8: the padded width must be at least 64 (upstream fails below 128);
  // 32 stays 32.
  CHECK_THROWS_WITH(RaftStereo(context(), golden.weightsPath, 64, 32, 1),
                    "image 32x64 is too narrow for 'raft-stereo-realtime': its 4 correlation levels at 1/8 need a "
                    "width of at least 64 pixels");
  CHECK_THROWS_WITH(RaftStereo(context(), golden.weightsPath, 64, 96, 0), "iterations must be at least 1, got 0");
  const Golden igev = loadGolden("igev-tiny_64x96", "igev");
  CHECK_THROWS_WITH(RaftStereo(context(), igev.weightsPath, 64, 96, 1),
                    doctest::Contains("hold model 'igev-tiny', expected a RAFT-Stereo model"));
}
